from xmodal.ingest import load_scalers
from xmodal.logs import run_step
from xmodal.rawformat import read_metadata
from xmodal.windows import make_windows

sm = snakemake  # noqa: F821 (injected by Snakemake)
p = sm.params
run_step(sm.log[0], lambda: make_windows(
    sm.input.signals, sm.input.labels, load_scalers(sm.input.scalers), p.length, p.stride,
    read_metadata(sm.input.metadata)["frame_rate_hz"], sm.output[0],
))
