from xmodal.core.logs import run_step
from xmodal.datasets.informativeness import check

sm = snakemake  # noqa: F821 (injected by Snakemake)
p = sm.params
run_step(sm.log[0], lambda: check(sm.input.train, sm.input.test, p.shape_values, p.seed, p.n_estimators, sm.output[0]))
