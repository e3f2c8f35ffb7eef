from xmodal.core.logs import run_step
from xmodal.raw.metadata import read_metadata
from xmodal.sim.diagnostics import sequence_physics

sm = snakemake  # noqa: F821 (injected by Snakemake)
run_step(
    sm.log[0],
    lambda: sequence_physics(sm.input.shards, read_metadata(sm.input.metadata), sm.output.table, sm.output.summary),
)
