"""Recognition metrics of an experiment: per object, per seed and overall, with 95 % confidence
intervals across seeds, the constant guess from the training labels beside every model, each model's
margin over it, flags for models whose predictions are constant, and the claims."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from xmodal.core import targets as tg
from xmodal.evaluate import figures
from xmodal.evaluate.claims import (
    ANSWER_COLUMN,
    ClaimRules,
    claims_markdown,
    claims_table,
    first_epoch_errors,
    mean_ci,
    training_start,
)
from xmodal.evaluate.models import CONSTANT, METRIC_OF, MODEL_NAMES, VISION
from xmodal.learn import metrics as learn_metrics
from xmodal.raw.metadata import DatasetMetadata

log = logging.getLogger("xmodal.evaluate")

RUN_OF = {name: run for run, name in MODEL_NAMES.items()}  # display name -> run key
METRICS = {"position_error_mm": "mean", "orientation_error_deg": "mean", "shape_correct": "mean"}
# the paper's offline test results (Saito et al., Results section); shown only for the paper's set-up,
# the simulated twin (dataset.yaml source: simulate)
PAPER_SOURCE = "simulate"
PAPER = {
    "vision (phase 1)": {"position_error_mm": None, "orientation_error_deg": None, "shape_accuracy": 0.639},
    "proposed (head)": {"position_error_mm": 23.80, "orientation_error_deg": 11.84, "shape_accuracy": 0.711},
    "baseline (none)": {"position_error_mm": 42.08, "orientation_error_deg": 25.29, "shape_accuracy": 0.474},
}


def _errors(y_true: np.ndarray, y_pred: np.ndarray, objects: np.ndarray, meta: DatasetMetadata) -> pd.DataFrame:
    return pd.DataFrame(
        {"object": objects, **tg.target_errors(y_true, y_pred, meta.is_sphere(objects), meta.shape_values)}
    )


def vision_errors(latent_paths: list, seeds: list, meta: DatasetMetadata) -> pd.DataFrame:
    """Phase 1's test errors per image; an empty table where the dataset has no phase 1 (no snapshots)."""
    parts = []
    for path, seed in zip(latent_paths, seeds):
        data = np.load(path)
        part = _errors(data["test_y"], data["test_pred"], data["test_object"], meta)
        part.insert(0, "seed", seed)
        part.insert(0, "model", VISION)
        part["split"], part["unit"] = "test", "image"
        parts.append(part)
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def _answers(pred: pd.DataFrame, model: str, seed: int, predicted: np.ndarray, meta: DatasetMetadata) -> list:
    """Per window, and per sequence (its last window: one answer per recording, as the paper counts)."""
    pred = pred.assign(**{f"pred_{c}": predicted[:, i] for i, c in enumerate(tg.TARGETS)})
    pred = pred[pred["split"] != "train"]
    last = pred["end_step"] == pred.groupby(["split", "object", "recording"])["end_step"].transform("max")
    parts = []
    for unit, rows in (("window", pred), ("sequence", pred[last])):
        part = _errors(
            rows[[f"true_{c}" for c in tg.TARGETS]].to_numpy(),
            rows[[f"pred_{c}" for c in tg.TARGETS]].to_numpy(),
            rows["object"].to_numpy(),
            meta,
        )
        part.insert(0, "seed", seed)
        part.insert(0, "model", model)
        part["recording"] = rows["recording"].to_numpy()
        part["split"], part["unit"] = rows["split"].to_numpy(), unit
        parts.append(part)
    return parts


def haptic_errors(prediction_paths: list, strategies: list, seeds: list, meta: DatasetMetadata) -> pd.DataFrame:
    """Every run's errors per window and per sequence, and those of the constant guess (one set)."""
    parts = []
    for path, strategy, seed in zip(prediction_paths, strategies, seeds):
        pred = pd.read_parquet(path)
        parts += _answers(pred, MODEL_NAMES[strategy], seed, pred[[f"pred_{c}" for c in tg.TARGETS]].to_numpy(), meta)
    if prediction_paths:  # every run of an experiment trains on the same training windows
        pred = pd.read_parquet(prediction_paths[0])
        guess = constant_guess(pred[pred["split"] == "train"], meta)
        parts += _answers(pred, CONSTANT, 0, np.tile(guess, (len(pred), 1)), meta)
    return pd.concat(parts, ignore_index=True)


def constant_guess(train: pd.DataFrame, meta: DatasetMetadata) -> np.ndarray:
    """One answer for every window from the training windows' labels alone: the mean position, the
    angle with the least mean orientation error (0.1° grid; spheres have none), the majority shape."""
    y = train[[f"true_{c}" for c in tg.TARGETS]].to_numpy(dtype=float)
    guess = np.empty(len(tg.TARGETS))
    guess[:2] = y[:, :2].mean(axis=0)
    oriented = ~meta.is_sphere(train["object"].to_numpy())
    candidates = np.arange(0.0, 180.0, 0.1)
    if oriented.any():
        theta = tg.theta_deg(y[oriented, 2], y[oriented, 3])
        error = np.abs((candidates[:, None] - theta[None, :] + 90.0) % 180.0 - 90.0).mean(axis=1)
        best = np.radians(2 * candidates[int(np.argmin(error))])
    else:
        best = 0.0
    guess[2:4] = np.sin(best), np.cos(best)
    classes = tg.shape_class(y[:, 4], meta.shape_values)
    values = np.sort(np.asarray(meta.shape_values, dtype=float))
    guess[4] = values[np.bincount(classes, minlength=len(values)).argmax()]
    return guess


def constant_curve_level(runs: list[dict]) -> float | None:
    """The training curves' error (learn.models.outputs.prediction_error: squared error summed over the
    five outputs on the model scale, mean over test windows) of one constant answer, the training
    windows' mean of every output; None without a phase-2 run."""
    paths = [r["predictions"] for r in runs if r.get("history") is not None]
    if not paths:
        return None
    pred = pd.read_parquet(paths[0])  # every run of an experiment has the same windows
    columns = [f"true_{c}" for c in tg.TARGETS]
    train = pred.loc[pred["split"] == "train", columns].to_numpy(dtype=float)
    test = pred.loc[pred["split"] == "test", columns].to_numpy(dtype=float)
    return float(((test - train.mean(axis=0)) ** 2).sum(axis=1).mean())


def collapse_flags(runs: list[dict], meta: DatasetMetadata) -> pd.DataFrame:
    """Per (model, seed): whether its test-window predictions are constant, per target, by the rule
    training applies to the validation windows (learn.metrics.collapse_flags), the test labels'
    spread standing for the training labels'; beside it, training's own flag on the validation
    windows (metrics.json `collapsed`, any target). runs: [{strategy, seed, predictions, metrics}]."""
    rows = []
    for run in runs:
        test = pd.read_parquet(run["predictions"]).query("split == 'test'")
        everything = np.arange(len(test))
        flags = learn_metrics.collapse_flags(
            test[[f"true_{c}" for c in tg.TARGETS]].to_numpy(dtype=float),
            test[[f"pred_{c}" for c in tg.TARGETS]].to_numpy(dtype=float),
            test["object"].to_numpy(),
            everything,
            everything,
            meta,
        )
        on_validation = json.loads(Path(run["metrics"]).read_text())["collapsed"]
        rows.append(
            {
                "model": MODEL_NAMES[run["strategy"]],
                "seed": run["seed"],
                **{f"collapsed_{t}": flags[t] for t in METRIC_OF},
                "collapsed_on_validation": any(on_validation.values()),
            }
        )
    columns = ["model", "seed", *(f"collapsed_{t}" for t in METRIC_OF), "collapsed_on_validation"]
    flags = pd.DataFrame(rows, columns=columns)
    flags["collapsed"] = flags[[f"collapsed_{t}" for t in METRIC_OF]].any(axis=1)
    for r in flags[flags["collapsed"]].itertuples():
        which = [t for t in METRIC_OF if getattr(r, f"collapsed_{t}")]
        log.warning("%s, seed %d: constant test predictions for %s", r.model, r.seed, ", ".join(which))
    return flags


def constant_targets(pred: pd.DataFrame | None, meta: DatasetMetadata) -> list[str]:
    """The targets whose label is the same in every window of the dataset (say, recordings labelled
    with one fixed pose): no model can be scored on them. pred: one run's prediction table (every run
    of an experiment has the same windows and labels); None without runs."""
    if pred is None:
        return []
    oriented = pred[~meta.is_sphere(pred["object"].to_numpy())]
    fixed = []
    for target, rows, columns in (
        ("position", pred, ["x_mm", "y_mm"]),
        ("orientation", oriented, ["sin2t", "cos2t"]),
        ("shape", pred, ["shape_label"]),
    ):
        values = rows[[f"true_{c}" for c in columns]].to_numpy(dtype=float)
        if len(values) and np.allclose(values, values[0]):
            fixed.append(target)
    return fixed


def per_seed(errors: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Per (by, seed): each metric's mean and the number of answers it averages (n_<metric>; spheres
    have no orientation)."""
    agg = errors.groupby(by + ["seed"]).agg(
        n=("position_error_mm", "size"),
        position_error_mm=("position_error_mm", "mean"),
        orientation_error_deg=("orientation_error_deg", "mean"),
        shape_accuracy=("shape_correct", "mean"),
        n_position_error_mm=("position_error_mm", "count"),
        n_orientation_error_deg=("orientation_error_deg", "count"),
        n_shape_accuracy=("shape_correct", "count"),
    )
    return agg.reset_index()


def with_ci(seeds: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    rows = []
    for key, grp in seeds.groupby(by):
        row = dict(zip(by, key if isinstance(key, tuple) else (key,)))
        row["seeds"] = int(grp["seed"].nunique())
        row["n_per_seed"] = int(grp["n"].iloc[0])
        for metric in METRIC_OF.values():
            bounds = (0.0, 1.0) if metric == "shape_accuracy" else None
            row[metric], row[f"{metric}_ci_low"], row[f"{metric}_ci_high"] = mean_ci(grp[metric].to_numpy(), bounds)
            row[f"n_{metric}"] = int(grp[f"n_{metric}"].iloc[0])
        rows.append(row)
    return pd.DataFrame(rows)


def constant_margins(seeds: pd.DataFrame) -> pd.DataFrame:
    """Each model's margin over the constant guess on the same split and unit, per seed, then its mean
    and 95 % interval; 'beats' when the interval lies wholly on the better side (lower error, higher
    accuracy); undecided (None) without an interval (one seed, or seeds that agree exactly)."""
    guess = seeds[seeds["model"] == CONSTANT].set_index(["split", "unit"])
    rows = []
    for (model, split, unit), grp in seeds[~seeds["model"].isin([CONSTANT, VISION])].groupby(
        ["model", "split", "unit"]
    ):
        if (split, unit) not in guess.index:
            continue
        reference = guess.loc[(split, unit)]
        for metric in METRIC_OF.values():
            margin = grp[metric].to_numpy() - float(reference[metric])
            mean, low, high = mean_ci(margin)
            better = high < 0 if metric != "shape_accuracy" else low > 0
            rows.append(
                {
                    "model": model,
                    "split": split,
                    "unit": unit,
                    "metric": metric,
                    "constant": float(reference[metric]),
                    "margin": mean,
                    "margin_ci_low": low,
                    "margin_ci_high": high,
                    "beats_constant": None if np.isnan(low) else bool(better),  # no interval, no verdict
                    "seeds": len(grp),
                }
            )
    return pd.DataFrame(rows)


def paired_difference(seeds: pd.DataFrame, treated: str, control: str, by: list[str]) -> pd.DataFrame:
    """treated - control per seed (same seed, same data), then mean and 95 % CI over seeds."""
    rows = []
    for key, grp in seeds.groupby(by):
        a = grp[grp["model"] == treated].set_index("seed")
        b = grp[grp["model"] == control].set_index("seed")
        common = a.index.intersection(b.index)
        if len(common) == 0:
            continue
        row = {
            **dict(zip(by, key if isinstance(key, tuple) else (key,))),
            "difference": f"{treated} - {control}",
            "seeds": len(common),
        }
        for metric in ("position_error_mm", "orientation_error_deg", "shape_accuracy"):
            row[metric], row[f"{metric}_ci_low"], row[f"{metric}_ci_high"] = mean_ci(
                (a.loc[common, metric] - b.loc[common, metric]).to_numpy()
            )
        rows.append(row)
    return pd.DataFrame(rows)


def reproduction_table(overall: pd.DataFrame, meta: DatasetMetadata, left_out: list[str]) -> pd.DataFrame:
    """The dataset's test numbers for the paper's three models (per sequence for phase 2, per image
    for vision), with the paper's beside them only where the dataset is the paper's set-up (the twin);
    metrics of targets in `left_out` (constant across the dataset) are not reported."""
    rows = []
    for model, paper in PAPER.items():
        unit = "image" if model.startswith("vision") else "sequence"
        ours = overall[(overall["model"] == model) & (overall["split"] == "test") & (overall["unit"] == unit)]
        if ours.empty:
            continue
        ours = ours.iloc[0]
        for target, metric in METRIC_OF.items():
            if target in left_out:
                continue
            row = {
                "model": model,
                "metric": metric,
                "dataset": meta.name,
                "value": ours[metric],
                "ci_low": ours[f"{metric}_ci_low"],
                "ci_high": ours[f"{metric}_ci_high"],
                "seeds": ours["seeds"],
                "n_per_seed": ours[f"n_{metric}"],
            }
            if meta.source == PAPER_SOURCE:
                row["paper"] = paper[metric]
            rows.append(row)
    return pd.DataFrame(rows)


def label_distribution(pred: pd.DataFrame | None, meta: DatasetMetadata, bin_deg: float = 10.0) -> pd.DataFrame:
    """The training windows' orientation labels (objects with an orientation) in bins of bin_deg, from
    one run's prediction table (None without runs)."""
    if pred is None:
        return pd.DataFrame(columns=["low_deg", "high_deg", "windows", "share"])
    train = pred[(pred["split"] == "train") & ~meta.is_sphere(pred["object"].to_numpy())]
    theta = tg.theta_deg(train["true_sin2t"].to_numpy(), train["true_cos2t"].to_numpy())
    edges = np.arange(0.0, 180.0 + bin_deg, bin_deg)
    counts, _ = np.histogram(theta, bins=edges)
    return pd.DataFrame(
        {"low_deg": edges[:-1], "high_deg": edges[1:], "windows": counts, "share": counts / max(1, counts.sum())}
    )


def majority_shares(errors: pd.DataFrame) -> pd.DataFrame:
    """Per split and unit: the share of the most frequent true shape class (the constant guess's
    accuracy if it guessed with hindsight), beside 1 / classes present."""
    answers = errors[(errors["model"] == CONSTANT)]
    rows = []
    for (split, unit), grp in answers.groupby(["split", "unit"]):
        counts = grp["shape_true"].value_counts()
        rows.append(
            {
                "split": split,
                "unit": unit,
                "majority_share": float(counts.iloc[0] / counts.sum()),
                "classes": int(len(counts)),
                "answers": int(counts.sum()),
            }
        )
    return pd.DataFrame(rows)


def best_epochs(runs: list[dict], budgets: dict[str, int]) -> pd.DataFrame:
    """Per trained model: the distribution of its seeds' best epochs against the epoch cap; a best
    epoch at the cap says the budget may have cut the model short."""
    rows = []
    for run in runs:
        if run["strategy"] not in budgets:  # the trees reference has no epochs
            continue
        metrics = json.loads(Path(run["metrics"]).read_text())
        rows.append(
            {
                "model": MODEL_NAMES[run["strategy"]],
                "best_epoch": metrics["best_epoch"],
                "cap": budgets[run["strategy"]],
            }
        )
    frame = pd.DataFrame(rows, columns=["model", "best_epoch", "cap"])
    table = frame.groupby("model", sort=False).agg(
        seeds=("best_epoch", "size"),
        cap=("cap", "first"),
        best_epoch_median=("best_epoch", "median"),
        best_epoch_min=("best_epoch", "min"),
        best_epoch_max=("best_epoch", "max"),
        at_cap=("best_epoch", lambda e: int((e >= frame.loc[e.index, "cap"]).sum())),
    )
    table["share_below_cap"] = 1 - table["at_cap"] / table["seeds"]
    return table.reset_index()


def to_markdown(frame: pd.DataFrame) -> str:
    return frame.to_markdown(index=False, floatfmt=".3f") + "\n"


def evaluate(
    vision_errors_df: pd.DataFrame,
    haptic_errors_df: pd.DataFrame,
    out_dir: Path | str,
    meta: DatasetMetadata,
    rules: ClaimRules,
    starts: pd.DataFrame | None = None,
    collapsed: pd.DataFrame | None = None,
    left_out: list[str] | None = None,
    labels: pd.DataFrame | None = None,
    curves: pd.DataFrame | None = None,
    epochs: pd.DataFrame | None = None,
) -> dict:
    """The experiment's tables. starts: each (model, seed)'s first-epoch test error
    (claims.first_epoch_errors); collapsed: collapse_flags; left_out: targets constant across the
    dataset (constant_targets), not scored; labels: label_distribution; curves: claims.training_start;
    epochs: best_epochs."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    left_out = left_out or []
    errors = pd.concat([f for f in (vision_errors_df, haptic_errors_df) if not f.empty], ignore_index=True)
    for target in left_out:  # no model can be scored on a target that never varies
        errors[ANSWER_COLUMN[METRIC_OF[target]]] = np.nan
    errors.to_parquet(out / "errors.parquet", index=False)
    seeds = per_seed(errors, ["model", "split", "unit"])
    if starts is not None and not starts.empty:
        seeds = seeds.merge(starts, on=["model", "seed"], how="left")
    if collapsed is not None and not collapsed.empty:
        seeds = seeds.merge(collapsed, on=["model", "seed"], how="left")
    claims = claims_table(seeds, rules, errors)
    overall = with_ci(seeds, ["model", "split", "unit"])
    if collapsed is not None and not collapsed.empty:
        counts = (
            collapsed.groupby("model")[["collapsed_on_validation", "collapsed"]]
            .sum()
            .rename(columns={"collapsed_on_validation": "collapsed_validation_seeds", "collapsed": "collapsed_seeds"})
            .reset_index()
        )
        overall = overall.merge(counts, on="model", how="left")
    by_object = with_ci(per_seed(errors, ["model", "split", "unit", "object"]), ["model", "split", "unit", "object"])
    diff = paired_difference(seeds, "proposed (head)", "baseline (none)", ["split", "unit"])
    repro = reproduction_table(overall, meta, left_out)
    margins = constant_margins(seeds)
    shares = majority_shares(errors)
    tables = {
        "per_seed": seeds,
        "overall": overall,
        "per_object": by_object,
        "paired_difference": diff,
        "reproduction": repro,
        "constant_margins": margins,
        "majority_shares": shares,
        "label_distribution": labels if labels is not None else pd.DataFrame(),
        "training_start": curves if curves is not None else pd.DataFrame(),
        "best_epochs": epochs if epochs is not None else pd.DataFrame(),
    }
    for name, frame in tables.items():
        frame.to_csv(out / f"{name}.csv", index=False)
        (out / f"{name}.md").write_text(to_markdown(frame) if not frame.empty else "(none)\n")
    claims.to_csv(out / "claims.csv", index=False)
    (out / "claims.md").write_text(claims_markdown(claims, rules))
    summary = {
        "dataset": meta.name,
        "left_out_targets": {
            target: "the label is the same in every window of the dataset (a fixed pose): no model can be scored on it"
            for target in left_out
        },
        "collapsed_runs": []
        if collapsed is None
        else collapsed[collapsed["collapsed"] | collapsed["collapsed_on_validation"]].to_dict(orient="records"),
        "reproduction": repro.to_dict(orient="records"),
        "paired_difference": diff.to_dict(orient="records"),
        "claims": claims.to_dict(orient="records"),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=_plain))
    return summary


def _plain(value):
    """JSON for numpy scalars."""
    return value.item() if hasattr(value, "item") else float(value)


def evaluate_experiment(
    vision_latents: list,
    vision_seeds: list,
    runs: list[dict],
    meta: DatasetMetadata,
    out_dir,
    figure_stems: dict,
    rules: ClaimRules,
    budgets: dict[str, int],
) -> dict:
    """runs: [{strategy, seed, predictions, history, metrics}]; budgets: each trained run's epoch cap.
    Writes tables to out_dir and the figures; without
    phase 1 (vision_latents empty: a dataset without snapshots) there is no vision row and no latent PCA."""
    shape_names = meta.shape_names
    paths, strategies, seeds = (
        [r["predictions"] for r in runs],
        [r["strategy"] for r in runs],
        [r["seed"] for r in runs],
    )
    vis = vision_errors(vision_latents, vision_seeds, meta)
    hap = haptic_errors(paths, strategies, seeds, meta)
    windows = pd.read_parquet(paths[0]) if paths else None  # the same windows and labels in every run
    left_out = constant_targets(windows, meta)
    for target in left_out:
        log.warning("%s is the same in every window of dataset %s: left out of every table", target, meta.name)
    histories: dict[str, list] = {}
    for r in runs:
        if r["history"] is not None:  # the trees reference has no epochs
            histories.setdefault(MODEL_NAMES[r["strategy"]], []).append(r["history"])
    summary = evaluate(
        vis,
        hap,
        out_dir,
        meta,
        rules,
        starts=first_epoch_errors(runs),
        collapsed=collapse_flags(runs, meta),
        left_out=left_out,
        labels=label_distribution(windows, meta),
        curves=training_start(runs, rules),
        epochs=best_epochs(runs, budgets),
    )
    errors = pd.concat([f for f in (vis, hap) if not f.empty], ignore_index=True)
    order = [VISION] * bool(vision_latents) + [MODEL_NAMES[s] for s in dict.fromkeys(strategies)]
    if vision_latents:
        figures.latent_pca(vision_latents[0], meta.shape_classes, figure_stems["latent_pca"])
    figures.training_curves(histories, figure_stems["training_curves"], constant_curve_level(runs))
    figures.error_boxplots(errors, order + [CONSTANT], figure_stems["error_boxplots"])
    tables = figures.confusion_tables(errors, order, shape_names, figure_stems["shape_confusion"])
    for model, table in tables.items():
        frame = pd.DataFrame(
            table, index=[f"true {s}" for s in shape_names], columns=[f"pred {s}" for s in shape_names]
        )
        frame.to_csv(Path(out_dir) / f"confusion_{RUN_OF.get(model, 'vision')}.csv")  # one file per run
    figures.untrained_results(errors, [m for m in order if m != VISION] + [CONSTANT], figure_stems["untrained"])
    return summary
