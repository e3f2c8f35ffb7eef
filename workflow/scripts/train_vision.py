from xmodal.core.logs import run_step
from xmodal.learn.vision import train_vision
from xmodal.raw.metadata import read_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
o = sm.output
run_step(
    sm.log[0],
    lambda: train_vision(
        sm.input.train,
        sm.input.test,
        read_metadata(sm.input.metadata),
        sm.params.settings,
        {
            "model": o.model,
            "history": o.history,
            "metrics": o.metrics,
            "latents": o.latents,
            "checkpoint": sm.params.checkpoint,
        },
    ),
)
