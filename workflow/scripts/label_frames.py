from xmodal.core.logs import run_step
from xmodal.label.labelling import label_frames
from xmodal.raw.metadata import read_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
run_step(
    sm.log[0],
    lambda: label_frames(
        sm.input.shard, read_metadata(sm.input.metadata), sm.wildcards.object, sm.params.labelling, sm.output[0]
    ),
)
