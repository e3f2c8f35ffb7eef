from pathlib import Path

from xmodal.core.logs import run_step
from xmodal.label.audit import audit

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, o = sm.input, sm.output
run_step(
    sm.log[0],
    lambda: audit(
        i.frame_labels,
        i.frame_shards,
        i.snapshot_labels,
        i.snapshot_shards,
        o.table,
        o.markdown,
        o.summary,
        Path(o.png).with_suffix(""),
    ),
)
