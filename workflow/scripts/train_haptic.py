from xmodal.logs import run_step
from xmodal.rawformat import read_metadata
from xmodal.training.phase2 import train_phase2

sm = snakemake  # noqa: F821 (injected by Snakemake)
o, p = sm.output, sm.params
run_step(sm.log[0], lambda: train_phase2(
    dict(zip(p.splits, sm.input.windows)), sm.input.transfer or None, sm.wildcards.strategy,
    read_metadata(sm.input.metadata), p.settings,
    {"model": o.model, "history": o.history, "metrics": o.metrics, "predictions": o.predictions, "checkpoint": p.checkpoint},
))
