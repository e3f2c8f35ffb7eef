from xmodal.audit import audit
from xmodal.logs import run_step

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, o = sm.input, sm.output
run_step(sm.log[0], lambda: audit(
    i.frame_labels, i.frame_shards, i.snapshot_labels, i.snapshot_shards, o.table, o.markdown, o.summary, o.png, o.svg
))
