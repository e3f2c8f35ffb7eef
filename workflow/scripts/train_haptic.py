from xmodal.core.logs import run_step
from xmodal.learn.haptic import seed_outputs, train_haptic
from xmodal.learn.trees import train_trees
from xmodal.raw.metadata import read_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
p = sm.params
windows = dict(zip(p.splits, sm.input.windows))
meta = read_metadata(sm.input.metadata)
outs = [seed_outputs(sm.output[0], seed) for seed in p.seeds]
if p.settings["model"] == "trees":
    run_step(sm.log[0], lambda: train_trees(windows, meta, p.settings, list(p.seeds), outs))
else:
    run_step(
        sm.log[0],
        lambda: train_haptic(
            windows,
            list(sm.input.transfers) or [None] * len(p.seeds),
            sm.wildcards.strategy,
            meta,
            p.settings,
            list(p.seeds),
            outs,
            window=p.window,
            scalers=sm.input.scalers,
            checkpoint=p.checkpoint,
        ),
    )
