from xmodal.core.logs import run_step
from xmodal.learn.haptic import train_haptic
from xmodal.raw.metadata import read_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
o, p = sm.output, sm.params
run_step(
    sm.log[0],
    lambda: train_haptic(
        dict(zip(p.splits, sm.input.windows)),
        sm.input.transfer or None,
        sm.wildcards.strategy,
        read_metadata(sm.input.metadata),
        p.settings,
        {
            "model": o.model,
            "history": o.history,
            "metrics": o.metrics,
            "predictions": o.predictions,
            "checkpoint": p.checkpoint,
        },
        window=p.window,
        scalers=sm.input.scalers,
    ),
)
