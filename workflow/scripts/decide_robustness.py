from xmodal.core.logs import run_step
from xmodal.evaluate.claims import ClaimRules
from xmodal.evaluate.robustness import decide_robustness

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, o, p = sm.input, sm.output, sm.params
run_step(
    sm.log[0],
    lambda: decide_robustness(
        dict(zip(p.datasets, i.per_seed)),
        p.seeds,
        p.strategies,
        ClaimRules.from_config(p.claims),
        o.table,
        o.markdown,
        o.per_dataset,
        o.models,
    ),
)
