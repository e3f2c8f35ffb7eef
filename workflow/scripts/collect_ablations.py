from pathlib import Path

from xmodal.core.logs import run_step
from xmodal.core.staging import replaced_files, stems
from xmodal.evaluate.ablations import collect

sm = snakemake  # noqa: F821 (injected by Snakemake)
o, p = sm.output, sm.params


def collect_axis():
    # the table, its markdown and the plot (png and svg) appear only together, and replace the previous
    # run's; the folder holds the other axes' files too
    folder = Path(o.table).parent
    with replaced_files({folder: stems(p.axis)}) as (staged,):
        table, markdown, plot = (staged / Path(f).relative_to(folder) for f in (o.table, o.markdown, o.plot))
        collect(sm.input.overall, p.axis, p.experiments, p.settings, table, markdown, str(plot).removesuffix(".png"))


run_step(sm.log[0], collect_axis)
