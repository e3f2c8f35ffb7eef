from xmodal.core.logs import run_step
from xmodal.evaluate.claims import ClaimRules
from xmodal.evaluate.evaluation import evaluate_experiment
from xmodal.evaluate.figures import FIGURES
from xmodal.raw.metadata import read_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, p = sm.input, sm.params
runs = [
    {"strategy": s, "seed": seed, "predictions": pred, "history": hist, "metrics": metrics}
    for (s, seed), pred, hist, metrics in zip(p.runs, p.predictions, p.histories, p.metrics)
]
stems = {name: f"{p.figure_dir}/{name}" for name in FIGURES}
run_step(
    sm.log[0],
    lambda: evaluate_experiment(
        i.latents,
        p.seeds,
        runs,
        read_metadata(i.metadata),
        p.out_dir,
        stems,
        ClaimRules.from_config(p.claims),
        dict(p.budgets),
    ),
)
