from xmodal.core.logs import run_step
from xmodal.core.staging import staged_paths
from xmodal.evaluate.claims import ClaimRules
from xmodal.evaluate.robustness import decide_robustness

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, o, p = sm.input, sm.output, sm.params


def decide_staged():
    with staged_paths(o.table, o.markdown, o.per_dataset, o.models) as outputs:
        decide_robustness(
            dict(zip(p.datasets, i.per_seed)), p.seeds, p.strategies, ClaimRules.from_config(p.claims), *outputs
        )


run_step(sm.log[0], decide_staged)
