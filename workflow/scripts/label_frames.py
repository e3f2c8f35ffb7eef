from xmodal.labelling import label_sequences
from xmodal.logs import run_step
from xmodal.rawformat import read_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
run_step(sm.log[0], lambda: label_sequences(
    sm.input.shard, read_metadata(sm.input.metadata), sm.wildcards.object, sm.params.labelling, sm.output[0]
))
