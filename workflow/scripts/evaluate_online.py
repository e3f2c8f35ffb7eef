from pathlib import Path

from xmodal.core.logs import run_step
from xmodal.core.staging import EVERY_FILE, replaced_files, stems
from xmodal.evaluate.online import evaluate_online
from xmodal.raw.metadata import read_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, o, p = sm.input, sm.output, sm.params
FIGURE_STEMS = ("trained", "untrained", "snapshots")


def evaluate():
    # the tables and every figure (png and svg) appear only if the whole evaluation succeeds, and replace
    # the previous run's: the online folder is this job's alone, the figures folder holds the experiment's too
    tables, figures = Path(o.table).parent, Path(o.trained).parent
    owned = {tables: EVERY_FILE, figures: stems(*(Path(p.stems[k]).name for k in FIGURE_STEMS))}
    with replaced_files(owned) as (staged_tables, staged_figures):
        evaluate_online(
            p.model,
            i.scalers,
            read_metadata(i.metadata),
            i.shards,
            i.labels,
            p.sequences,
            staged_tables / Path(o.tracks).relative_to(tables),
            staged_tables / Path(o.table).relative_to(tables),
            staged_tables / Path(o.markdown).relative_to(tables),
            *(str(staged_figures / Path(p.stems[k]).relative_to(figures)) for k in FIGURE_STEMS),
        )


run_step(sm.log[0], evaluate)
