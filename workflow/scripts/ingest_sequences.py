from xmodal.core.logs import run_step
from xmodal.ingest.signals import ingest_shard
from xmodal.raw.metadata import read_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
run_step(
    sm.log[0],
    lambda: ingest_shard(
        sm.input.shard, read_metadata(sm.input.metadata), sm.output[0], sm.params.rate_hz, sm.params.expected
    ),
)
