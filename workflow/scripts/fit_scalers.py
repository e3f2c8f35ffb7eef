from xmodal.core.logs import run_step
from xmodal.ingest.scaling import fit_scalers

sm = snakemake  # noqa: F821 (injected by Snakemake)
run_step(sm.log[0], lambda: fit_scalers(sm.input.signals, sm.output[0], sm.params.low, sm.params.high))
