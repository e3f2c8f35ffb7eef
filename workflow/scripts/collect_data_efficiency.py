from xmodal.core.logs import run_step
from xmodal.core.staging import EVERY_FILE, replaced_files
from xmodal.evaluate.claims import ClaimRules
from xmodal.evaluate.efficiency import collect_data_efficiency

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, p = sm.input, sm.params


def collect():
    # the tables beside the declared ones appear only if the whole collection succeeds, and replace the
    # previous run's (the folder is this job's alone)
    with replaced_files({p.out_dir: EVERY_FILE}) as (out_dir,):
        collect_data_efficiency(i.per_seed, p.sizes, out_dir, ClaimRules.from_config(p.claims), i.errors)


run_step(sm.log[0], collect)
