from xmodal.core.logs import run_step
from xmodal.evaluate.efficiency import collect_data_efficiency

sm = snakemake  # noqa: F821 (injected by Snakemake)
run_step(sm.log[0], lambda: collect_data_efficiency(sm.input.per_seed, sm.params.sizes, sm.params.out_dir))
