from xmodal.logs import run_step
from xmodal.rawformat import read_metadata
from xmodal.training.phase1 import train_phase1

sm = snakemake  # noqa: F821 (injected by Snakemake)
o = sm.output
run_step(sm.log[0], lambda: train_phase1(
    sm.input.train, sm.input.test, read_metadata(sm.input.metadata), sm.params.settings,
    {"model": o.model, "history": o.history, "metrics": o.metrics, "latents": o.latents, "checkpoint": sm.params.checkpoint},
))
