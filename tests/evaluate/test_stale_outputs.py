"""A rerun's files replace the previous run's (issue 'Real logs, third pass', item 2): the evaluation
job run twice into the same folders through its workflow script, the second time failing at a figure;
Snakemake deletes only the declared outputs of a failed job, so the job itself removes the rest."""

import json
import runpy
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from helpers.metadata import small_metadata_record
from helpers.predictions import predictions, trained
from helpers.workflow import REPO
from xmodal.core.staging import replaced_files, stems
from xmodal.evaluate import figures

SCRIPT = REPO / "workflow/scripts/evaluate_experiment.py"
FOREIGN_FIGURE = "tracking_trained.png"  # evaluate_online's, in the same figures folder


@pytest.fixture
def inputs(tmp_path):
    """Phase-2 results of two strategies over two seeds, and the dataset's metadata file."""
    rng = np.random.default_rng(7)
    runs = []
    for seed in range(2):
        for strategy in ("head", "none"):
            path = predictions(tmp_path / f"{strategy}{seed}.parquet", rng, trained)
            metrics = tmp_path / f"{strategy}{seed}.json"
            metrics.write_text(json.dumps({"collapsed": {"shape": False}}))
            runs.append({"strategy": strategy, "seed": seed, "predictions": path, "history": None, "metrics": metrics})
    metadata = tmp_path / "dataset.yaml"
    metadata.write_text(yaml.safe_dump(small_metadata_record({"box_a": "box", "box_b": "box", "ball": "sphere"})))
    return runs, metadata


def run_job(experiment: Path, runs: list[dict], metadata: Path, config: dict) -> None:
    """workflow/scripts/evaluate_experiment.py as Snakemake runs it, into <experiment>/evaluation and /figures."""
    claims = {**config["claims"], "bootstrap": {"resamples": 50, "seed": 0}}
    job = SimpleNamespace(
        input=SimpleNamespace(latents=[], metadata=str(metadata)),
        params=SimpleNamespace(
            seeds=sorted({r["seed"] for r in runs}),
            claims=claims,
            runs=[(r["strategy"], r["seed"]) for r in runs],
            predictions=[str(r["predictions"]) for r in runs],
            histories=[r["history"] for r in runs],
            metrics=[str(r["metrics"]) for r in runs],
            budgets={},
            out_dir=str(experiment / "evaluation"),
            figure_dir=str(experiment / "figures"),
        ),
        log=[str(experiment / "evaluate_experiment.log")],
    )
    experiment.mkdir(parents=True, exist_ok=True)
    runpy.run_path(str(SCRIPT), init_globals={"snakemake": job})


def files_under(experiment: Path) -> set[str]:
    return {str(p.relative_to(experiment)) for p in experiment.rglob("*") if p.is_file() and p.suffix != ".log"}


def fail_at_error_boxplots(monkeypatch) -> None:
    save = figures.save_figure

    def save_or_fail(fig, stem, *args, **kwargs):
        if Path(stem).name == "error_boxplots":
            raise RuntimeError("the error box plots cannot be saved")
        save(fig, stem, *args, **kwargs)

    monkeypatch.setattr(figures, "save_figure", save_or_fail)


def test_a_failed_rerun_leaves_no_file_of_the_previous_run(tmp_path, inputs, config, monkeypatch):
    runs, metadata = inputs
    experiment = tmp_path / "results/twin/reproduction"
    run_job(experiment, runs, metadata, config)
    first = files_under(experiment)
    assert {"evaluation/best_epochs.csv", "evaluation/overall.md", "figures/error_boxplots.svg"} <= first
    (experiment / "figures" / FOREIGN_FIGURE).write_bytes(b"png")  # the online job's figure
    fail_at_error_boxplots(monkeypatch)
    with pytest.raises(RuntimeError, match="cannot be saved"):
        run_job(experiment, runs, metadata, config)
    assert files_under(experiment) == {f"figures/{FOREIGN_FIGURE}"}  # of the evaluation's, nothing
    assert sorted(p.name for p in experiment.iterdir()) == ["evaluate_experiment.log", "evaluation", "figures"]


def test_a_successful_rerun_leaves_exactly_its_own_files(tmp_path, inputs, config):
    runs, metadata = inputs
    experiment = tmp_path / "results/twin/reproduction"
    run_job(experiment, runs, metadata, config)
    assert "evaluation/confusion_head.csv" in files_under(experiment)
    (experiment / "figures" / FOREIGN_FIGURE).write_bytes(b"png")
    baseline_only = [r for r in runs if r["strategy"] == "none"]  # the rerun has no head model to confuse
    run_job(experiment, baseline_only, metadata, config)
    fresh = tmp_path / "fresh"
    run_job(fresh, baseline_only, metadata, config)
    assert files_under(experiment) == files_under(fresh) | {f"figures/{FOREIGN_FIGURE}"}


def test_other_owners_files_in_a_shared_folder_stay(tmp_path):
    """The ablation axes share one folder: a failed or successful rerun of one axis keeps the others."""
    folder = tmp_path / "ablations"
    with replaced_files({folder: stems("alpha")}) as (staged,):
        for suffix in (".csv", ".md", ".png", ".svg"):
            (staged / f"alpha{suffix}").write_text("first run")
    (folder / "beta.csv").write_text("the beta axis")
    with pytest.raises(RuntimeError), replaced_files({folder: stems("alpha")}) as (staged,):
        (staged / "alpha.csv").write_text("second run")
        raise RuntimeError("the plot fails")
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["ablations", "beta.csv"]
    with pytest.raises(ValueError, match="outside the files it owns"):
        with replaced_files({folder: stems("alpha")}) as (staged,):
            (staged / "gamma.csv").write_text("not this job's")
    assert sorted(p.name for p in folder.iterdir()) == ["beta.csv"]
