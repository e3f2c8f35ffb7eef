from xmodal.core.logs import run_step
from xmodal.core.staging import EVERY_FILE, replaced_files, stems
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


def evaluate():
    # every table and figure appears only if the whole evaluation succeeds, and replaces the previous
    # run's: the evaluation folder is this job's alone, the figures folder holds the online job's too
    with replaced_files({p.out_dir: EVERY_FILE, p.figure_dir: stems(*FIGURES)}) as (out_dir, figure_dir):
        evaluate_experiment(
            i.latents,
            p.seeds,
            runs,
            read_metadata(i.metadata),
            out_dir,
            {name: f"{figure_dir}/{name}" for name in FIGURES},
            ClaimRules.from_config(p.claims),
            dict(p.budgets),
        )


run_step(sm.log[0], evaluate)
