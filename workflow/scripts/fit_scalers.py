from xmodal.ingest import fit_scalers
from xmodal.logs import run_step

sm = snakemake  # noqa: F821 (injected by Snakemake)
run_step(sm.log[0], lambda: fit_scalers(sm.input.signals, sm.output[0], sm.params.low, sm.params.high))
