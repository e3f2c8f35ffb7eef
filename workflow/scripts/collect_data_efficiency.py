from xmodal.core.logs import run_step
from xmodal.evaluate.claims import ClaimRules
from xmodal.evaluate.efficiency import collect_data_efficiency

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, p = sm.input, sm.params
run_step(
    sm.log[0],
    lambda: collect_data_efficiency(i.per_seed, p.sizes, p.out_dir, ClaimRules.from_config(p.claims), i.errors),
)
