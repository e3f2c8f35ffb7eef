"""An experiment's tables from hand-made predictions: the constant guess from the training labels, the
collapse flag, targets a dataset never varies, and a lab dataset's tables without the paper's column."""

import json
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from helpers.metadata import small_metadata
from helpers.predictions import constant, predictions, trained
from xmodal.core import targets as tg
from xmodal.core.staging import staged_files
from xmodal.evaluate.claims import ClaimRules
from xmodal.evaluate.evaluation import (
    CONSTANT,
    collapse_flags,
    constant_guess,
    constant_targets,
    evaluate,
    evaluate_experiment,
    haptic_errors,
    label_distribution,
)
from xmodal.evaluate.figures import FIGURES
from xmodal.evaluate.models import MODEL_NAMES
from xmodal.evaluate.summary import summarise

META = small_metadata({"box_a": "box", "box_b": "box", "ball": "sphere"})


def test_the_constant_guess_comes_from_the_training_labels_only(tmp_path):
    rng = np.random.default_rng(1)
    path = predictions(
        tmp_path / "p.parquet", rng, trained, objects=("box_a", "box_a", "box_b", "ball"), thetas=[10.0, 12.0, 100.0]
    )
    pred = pd.read_parquet(path)
    train = pred[pred["split"] == "train"]
    guess = constant_guess(train, META)
    assert guess[:2] == pytest.approx(train[["true_x_mm", "true_y_mm"]].mean().to_numpy())
    # two thirds of the angles sit near 10-12°: the best single angle lies there, not at their mean
    assert 9.5 <= tg.theta_deg(np.array([guess[2]]), np.array([guess[3]]))[0] <= 12.5
    assert guess[4] == 0.2  # box_a is listed twice: the majority shape
    errors = haptic_errors([path], ["none"], [0], META)
    guessed = errors[errors["model"] == CONSTANT]
    assert set(guessed["split"]) == {"test"} and set(guessed["unit"]) == {"window", "sequence"}
    assert guessed["shape_pred"].nunique() == 1


def test_the_collapse_flag_fires_on_a_constant_model_and_not_on_a_trained_one(tmp_path):
    rng = np.random.default_rng(2)
    good = predictions(tmp_path / "good.parquet", rng, trained)
    flat = predictions(tmp_path / "flat.parquet", rng, constant)
    metrics = []
    for name, on_validation in (("good", False), ("flat", True)):
        metrics.append(tmp_path / f"{name}.json")
        metrics[-1].write_text(json.dumps({"collapsed": {"shape": on_validation, "position": False}}))
    runs = [
        {"strategy": strategy, "seed": 0, "predictions": path, "metrics": m}
        for strategy, path, m in zip(["head", "none"], [good, flat], metrics)
    ]
    flags = collapse_flags(runs, META).set_index("model")
    assert not flags.loc[MODEL_NAMES["head"], "collapsed"]
    stuck = flags.loc[MODEL_NAMES["none"]]
    assert stuck["collapsed"] and stuck["collapsed_position"] and stuck["collapsed_orientation"]
    assert stuck["collapsed_shape"] and stuck["collapsed_on_validation"]
    assert not flags.loc[MODEL_NAMES["head"], "collapsed_on_validation"]


def test_a_fixed_pose_dataset_leaves_position_and_orientation_out(tmp_path):
    rng = np.random.default_rng(3)
    path = predictions(tmp_path / "p.parquet", rng, constant, thetas=[0.0], fixed_pose=True)
    assert constant_targets(pd.read_parquet(path), META) == ["position", "orientation"]


def run_evaluate(tmp_path, meta, left_out=()):
    rng = np.random.default_rng(4)
    paths, strategies, seeds, runs = [], [], [], []
    for seed in range(3):
        for strategy in ("head", "none"):
            paths.append(predictions(tmp_path / f"{strategy}{seed}.parquet", rng, trained))
            strategies.append(strategy)
            seeds.append(seed)
            (tmp_path / f"{strategy}{seed}.json").write_text(json.dumps({"collapsed": {"shape": False}}))
            runs.append(
                {
                    "strategy": strategy,
                    "seed": seed,
                    "predictions": paths[-1],
                    "metrics": tmp_path / f"{strategy}{seed}.json",
                }
            )
    errors = haptic_errors(paths, strategies, seeds, meta)
    out = tmp_path / "evaluation"
    summary = evaluate(
        pd.DataFrame(),
        errors,
        out,
        meta,
        ClaimRules(bootstrap_resamples=200),
        collapsed=collapse_flags(runs, meta),
        left_out=list(left_out),
        labels=label_distribution(pd.read_parquet(paths[0]), meta),
    )
    return out, summary


def test_the_twin_is_set_beside_the_paper_and_every_table_has_the_constant_guess(tmp_path):
    out, summary = run_evaluate(tmp_path, META)
    repro = pd.read_csv(out / "reproduction.csv")
    assert "paper" in repro and set(repro["dataset"]) == {"test"}
    orientation = repro[repro["metric"] == "orientation_error_deg"]
    assert (orientation["n_per_seed"] == 6).all()  # the ball's sequences have no orientation
    assert set(repro.loc[repro["metric"] == "position_error_mm", "n_per_seed"]) == {9}
    overall = pd.read_csv(out / "overall.csv")
    assert CONSTANT in set(overall["model"]) and (overall["collapsed_seeds"].fillna(0) == 0).all()
    margins = pd.read_csv(out / "constant_margins.csv")
    test = margins[(margins["split"] == "test") & (margins["unit"] == "sequence")].set_index(["model", "metric"])
    assert test.loc[(MODEL_NAMES["head"], "position_error_mm"), "beats_constant"]
    assert {r["family"] for r in summary["claims"]} == {"head - none"}
    assert json.loads((out / "summary.json").read_text())["dataset"] == "test"
    shares = pd.read_csv(out / "majority_shares.csv").set_index(["split", "unit"])
    assert shares.loc[("test", "sequence"), "majority_share"] == pytest.approx(1 / 3)
    assert pd.read_csv(out / "label_distribution.csv")["windows"].sum() == 2 * 3 * 4


def test_a_lab_dataset_has_no_paper_column_and_leaves_fixed_targets_out(tmp_path):
    lab = replace(META, name="lab", source="rosbag")
    out, summary = run_evaluate(tmp_path, lab, left_out=["orientation"])
    repro = pd.read_csv(out / "reproduction.csv")
    assert "paper" not in repro and set(repro["dataset"]) == {"lab"}
    assert "orientation_error_deg" not in set(repro["metric"])
    assert "orientation" in summary["left_out_targets"]
    assert pd.read_csv(out / "overall.csv")["orientation_error_deg"].isna().all()


def test_best_epochs_are_counted_against_each_runs_cap(tmp_path):
    from xmodal.evaluate.evaluation import best_epochs

    runs = []
    for strategy, best in (("none", [40, 100, 55]), ("gru_none", [12, 30, 60])):
        for seed, epoch in enumerate(best):
            path = tmp_path / f"{strategy}{seed}.json"
            path.write_text(json.dumps({"best_epoch": epoch}))
            runs.append({"strategy": strategy, "seed": seed, "metrics": path})
    runs.append({"strategy": "trees", "seed": 0, "metrics": tmp_path / "absent.json"})
    table = best_epochs(runs, {"none": 100, "gru_none": 60}).set_index("model")
    assert table.loc[MODEL_NAMES["none"], "at_cap"] == 1 and table.loc[MODEL_NAMES["gru_none"], "at_cap"] == 1
    assert table.loc[MODEL_NAMES["none"], "best_epoch_median"] == 55
    assert table.loc[MODEL_NAMES["gru_none"], "share_below_cap"] == pytest.approx(2 / 3)
    assert MODEL_NAMES["trees"] not in table.index


def test_an_experiment_whose_test_objects_are_all_spheres_evaluates(tmp_path):
    """Issue 'real logs, second pass', item 1: no test answer has an orientation; the box plots once
    failed inside seaborn, leaving half the tables behind."""
    balls = small_metadata({"ball": "sphere", "small_ball": "sphere"})
    rng = np.random.default_rng(5)
    runs = []
    for seed in range(2):
        for strategy in ("head", "none"):
            path = predictions(tmp_path / f"{strategy}{seed}.parquet", rng, trained, objects=("ball", "small_ball"))
            metrics = tmp_path / f"{strategy}{seed}.json"
            metrics.write_text(json.dumps({"collapsed": {"shape": False}}))
            runs.append({"strategy": strategy, "seed": seed, "predictions": path, "history": None, "metrics": metrics})
    out, figures = tmp_path / "evaluation", tmp_path / "figures"
    figures.mkdir()  # as Snakemake makes the folders of a rule's outputs
    stems = {name: str(figures / name) for name in FIGURES}
    evaluate_experiment([], [], runs, balls, out, stems, ClaimRules(bootstrap_resamples=50), {})
    assert (figures / "error_boxplots.png").is_file()
    overall = pd.read_csv(out / "overall.csv")
    assert overall["orientation_error_deg"].isna().all() and overall["position_error_mm"].notna().all()


def test_a_failing_evaluation_leaves_none_of_its_files(tmp_path):
    out = tmp_path / "evaluation"
    with pytest.raises(RuntimeError, match="fails half-way"):
        with staged_files(out, tmp_path / "figures") as (tables, figures):
            (tables / "claims.csv").write_text("written before the failure")
            (figures / "plot.svg").write_text("<svg/>")
            raise RuntimeError("the evaluation fails half-way")
    assert not any(tmp_path.rglob("*.csv")) and not any(tmp_path.rglob("*.svg"))
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no scratch folder either
    with staged_files(out) as (tables,):
        (tables / "sub").mkdir()
        (tables / "sub" / "a.csv").write_text("1")
        (tables / "b.md").write_text("2")
    assert (out / "sub" / "a.csv").read_text() == "1" and (out / "b.md").read_text() == "2"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["evaluation"]


def test_the_training_summary_leaves_out_what_the_evaluation_left_out(tmp_path):
    """A fixed-pose lab dataset: summary.csv once listed sub-millimetre position errors beside the
    evaluation's tables, which leave position out."""
    scores = {"n": 4, "position_error_mm": 0.015, "orientation_error_deg": 0.2, "shape_accuracy": 0.75}
    metrics = tmp_path / "metrics.json"
    metrics.write_text(json.dumps({"strategy": "none", "seed": 0, "best_epoch": 3, "test": scores}))
    evaluation = tmp_path / "summary.json"
    evaluation.write_text(json.dumps({"left_out_targets": {"position": "fixed pose", "orientation": "fixed pose"}}))
    stats = summarise([], [metrics], tmp_path / "s.csv", tmp_path / "s.md", evaluation)
    assert "shape_accuracy_mean" in stats and not any(c.startswith(("position", "orientation")) for c in stats)
    assert "position is left out: fixed pose." in (tmp_path / "s.md").read_text()
    assert "position_error_mm_mean" in summarise([], [metrics], tmp_path / "t.csv", tmp_path / "t.md")


def test_the_training_curves_constant_is_the_training_means_error_on_the_test_windows(tmp_path):
    """Issue 'Models that learn every target', item 4: the curves show what one constant answer scores."""
    from xmodal.core import targets as tg
    from xmodal.evaluate.evaluation import constant_curve_level

    rows = []
    for split, values in (("train", [0.2, 0.4]), ("test", [0.5, 0.7])):
        for v in values:
            rows.append({"split": split, **{f"true_{c}": v for c in tg.TARGETS}})
    path = tmp_path / "predictions.parquet"
    pd.DataFrame(rows).to_parquet(path)
    # training mean 0.3 in every output; test errors 0.2 and 0.4 in each of the five outputs
    expected = 5 * (0.2**2 + 0.4**2) / 2
    assert constant_curve_level([{"predictions": path, "history": "h.csv"}]) == pytest.approx(expected)
    assert constant_curve_level([{"predictions": path, "history": None}]) is None  # trees only: no curves
