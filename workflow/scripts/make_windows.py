from xmodal.core.logs import run_step
from xmodal.datasets.windows import make_windows
from xmodal.ingest.scaling import load_scalers
from xmodal.raw.metadata import read_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
p = sm.params
run_step(
    sm.log[0],
    lambda: make_windows(
        sm.input.signals,
        sm.input.labels,
        load_scalers(sm.input.scalers),
        p.length,
        p.stride,
        read_metadata(sm.input.metadata).label_period_s,
        sm.output[0],
    ),
)
