from xmodal.core.logs import run_step
from xmodal.evaluate.ablations import collect

sm = snakemake  # noqa: F821 (injected by Snakemake)
o, p = sm.output, sm.params
stem = o.plot.removesuffix(".png")
run_step(sm.log[0], lambda: collect(sm.input.overall, p.axis, p.experiments, p.settings, o.table, o.markdown, stem))
