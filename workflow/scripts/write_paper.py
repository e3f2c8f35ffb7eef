from xmodal.core.logs import run_step
from xmodal.core.staging import replaced_files
from xmodal.paper.document import write_paper

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, p = sm.input, sm.params
PAPER_FILES = ("reproduction.md", "methods.md", "figures/*")


def write_staged():
    # paper/ changes as a whole or not at all: no mix of this run's files and the last one's (an ablation
    # plot the configuration no longer includes goes); twin-digests.json there is committed, not written
    with replaced_files({p.out_dir: PAPER_FILES}) as (out_dir,):
        write_paper(
            p.evaluation_dir,
            i.claims,
            p.figure_dir,
            i.audit_png,
            i.audit,
            i.informativeness,
            i.physics,
            i.methods,
            i.online,
            dict(zip(p.ablation_axes, zip(i.ablations, i.ablation_plots))),
            dict(zip(("claims", "table", "figure"), i.efficiency)) or None,
            dict(zip(("claims", "models"), i.robustness)) or None,
            i.twin_digests,
            out_dir,
            p.command,
            p.settings,
            p.online_run,
        )


run_step(sm.log[0], write_staged)
