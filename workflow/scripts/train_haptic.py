from xmodal.core.logs import run_step
from xmodal.learn.haptic import seed_outputs, train_haptic
from xmodal.raw.metadata import read_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
p = sm.params
run_step(
    sm.log[0],
    lambda: train_haptic(
        dict(zip(p.splits, sm.input.windows)),
        list(sm.input.transfers) or [None] * len(p.seeds),
        sm.wildcards.strategy,
        read_metadata(sm.input.metadata),
        p.settings,
        list(p.seeds),
        [seed_outputs(sm.output[0], seed) for seed in p.seeds],
        window=p.window,
        scalers=sm.input.scalers,
        checkpoint=p.checkpoint,
    ),
)
