from xmodal.core.logs import run_step
from xmodal.evaluate.summary import summarise

sm = snakemake  # noqa: F821 (injected by Snakemake)
run_step(sm.log[0], lambda: summarise(sm.input.vision, sm.params.haptic, sm.output.table, sm.output.markdown))
