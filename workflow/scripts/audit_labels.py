from pathlib import Path

from xmodal.core.logs import run_step
from xmodal.core.staging import staged_paths
from xmodal.label.audit import audit

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, o = sm.input, sm.output


def audit_staged():
    # the tables and the figure (png and its svg) appear only together
    with staged_paths(o.table, o.markdown, o.summary, o.png) as (table, markdown, summary, png):
        audit(
            i.frame_labels,
            i.frame_shards,
            i.snapshot_labels,
            i.snapshot_shards,
            table,
            markdown,
            summary,
            Path(png).with_suffix(""),
        )


run_step(sm.log[0], audit_staged)
