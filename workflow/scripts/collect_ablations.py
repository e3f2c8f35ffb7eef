from xmodal.core.logs import run_step
from xmodal.evaluate.ablations import collect

sm = snakemake  # noqa: F821 (injected by Snakemake)
o, p = sm.output, sm.params
run_step(sm.log[0], lambda: collect(sm.input.overall, p.experiments, p.axes, p.settings, o.table, o.markdown, o.plots))
