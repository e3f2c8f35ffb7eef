from xmodal.core.logs import run_step
from xmodal.evaluate.online import evaluate_online
from xmodal.raw.metadata import read_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, o, p = sm.input, sm.output, sm.params
run_step(
    sm.log[0],
    lambda: evaluate_online(
        p.model,
        i.scalers,
        read_metadata(i.metadata),
        i.shards,
        i.labels,
        p.sequences,
        o.tracks,
        o.table,
        o.markdown,
        p.stems["trained"],
        p.stems["untrained"],
        p.stems["snapshots"],
    ),
)
