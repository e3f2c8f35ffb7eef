from xmodal.core.logs import run_step
from xmodal.evaluate.summary import summarise

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, o = sm.input, sm.output
run_step(sm.log[0], lambda: summarise(i.vision, sm.params.haptic, o.table, o.markdown, i.evaluation))
