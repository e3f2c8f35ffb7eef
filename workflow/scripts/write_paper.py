from xmodal.core.logs import run_step
from xmodal.paper import write_paper

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, p = sm.input, sm.params
run_step(
    sm.log[0],
    lambda: write_paper(
        p.evaluation_dir,
        i.claims,
        p.figure_dir,
        i.audit_png,
        i.audit,
        i.informativeness,
        i.physics,
        i.methods,
        i.online,
        (i.ablations or [None])[0],
        p.out_dir,
        p.command,
        p.settings,
    ),
)
