from xmodal.core.logs import run_step
from xmodal.core.staging import staged_paths
from xmodal.evaluate.summary import summarise

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, o = sm.input, sm.output


def summarise_staged():
    with staged_paths(o.table, o.markdown) as (table, markdown):
        summarise(i.vision, sm.params.haptic, table, markdown, i.evaluation)


run_step(sm.log[0], summarise_staged)
