from xmodal.core.logs import run_step
from xmodal.datasets.snapshots import build_snapshot_set

sm = snakemake  # noqa: F821 (injected by Snakemake)
run_step(sm.log[0], lambda: build_snapshot_set(sm.input.shards, sm.input.labels, sm.output[0]))
