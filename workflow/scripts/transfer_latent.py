from xmodal.logs import run_step
from xmodal.transfer import build_transfer

sm = snakemake  # noqa: F821 (injected by Snakemake)
p = sm.params
run_step(sm.log[0], lambda: build_transfer(
    sm.input.model, dict(zip(p.splits, sm.input.windows)), p.sequences, p.window_length, p.rate_hz, sm.output[0]
))
