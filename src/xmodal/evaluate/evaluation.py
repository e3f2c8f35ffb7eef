"""Recognition metrics of an experiment: per object, per seed and overall, with 95 % confidence
intervals across seeds, and the paired difference between a transfer strategy and the baseline."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from xmodal.core import targets as tg
from xmodal.evaluate import figures
from xmodal.evaluate.claims import claims_markdown, claims_table, first_epoch_errors, mean_ci
from xmodal.evaluate.models import MODEL_NAMES, VISION
from xmodal.raw.metadata import DatasetMetadata

RUN_OF = {name: run for run, name in MODEL_NAMES.items()}  # display name -> run key
METRICS = {"position_error_mm": "mean", "orientation_error_deg": "mean", "shape_correct": "mean"}
# the paper's offline test results (Saito et al., Results section)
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


def haptic_errors(prediction_paths: list, strategies: list, seeds: list, meta: DatasetMetadata) -> pd.DataFrame:
    """Per window, and per sequence (its last window: one answer per recording, as the paper counts)."""
    parts = []
    for path, strategy, seed in zip(prediction_paths, strategies, seeds):
        pred = pd.read_parquet(path)
        pred = pred[pred["split"] != "train"]
        last = pred["end_step"] == pred.groupby(["split", "object", "recording"])["end_step"].transform("max")
        for unit, rows in (("window", pred), ("sequence", pred[last])):
            part = _errors(
                rows[[f"true_{c}" for c in tg.TARGETS]].to_numpy(),
                rows[[f"pred_{c}" for c in tg.TARGETS]].to_numpy(),
                rows["object"].to_numpy(),
                meta,
            )
            part.insert(0, "seed", seed)
            part.insert(0, "model", MODEL_NAMES[strategy])
            part["split"], part["unit"] = rows["split"].to_numpy(), unit
            parts.append(part)
    return pd.concat(parts, ignore_index=True)


def per_seed(errors: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    agg = errors.groupby(by + ["seed"]).agg(
        n=("position_error_mm", "size"),
        position_error_mm=("position_error_mm", "mean"),
        orientation_error_deg=("orientation_error_deg", "mean"),
        shape_accuracy=("shape_correct", "mean"),
    )
    return agg.reset_index()


def with_ci(seeds: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    rows = []
    for key, grp in seeds.groupby(by):
        row = dict(zip(by, key if isinstance(key, tuple) else (key,)))
        row["seeds"] = int(grp["seed"].nunique())
        row["n_per_seed"] = int(grp["n"].iloc[0])
        for metric in ("position_error_mm", "orientation_error_deg", "shape_accuracy"):
            bounds = (0.0, 1.0) if metric == "shape_accuracy" else None
            row[metric], row[f"{metric}_ci_low"], row[f"{metric}_ci_high"] = mean_ci(grp[metric].to_numpy(), bounds)
        rows.append(row)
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


def reproduction_table(overall: pd.DataFrame) -> pd.DataFrame:
    """Our test numbers (per sequence for phase 2, per image for vision) beside the paper's."""
    rows = []
    for model, paper in PAPER.items():
        unit = "image" if model.startswith("vision") else "sequence"
        ours = overall[(overall["model"] == model) & (overall["split"] == "test") & (overall["unit"] == unit)]
        if ours.empty:
            continue
        ours = ours.iloc[0]
        for metric in ("position_error_mm", "orientation_error_deg", "shape_accuracy"):
            rows.append(
                {
                    "model": model,
                    "metric": metric,
                    "paper": paper[metric],
                    "twin": ours[metric],
                    "twin_ci_low": ours[f"{metric}_ci_low"],
                    "twin_ci_high": ours[f"{metric}_ci_high"],
                    "seeds": ours["seeds"],
                    "n_per_seed": ours["n_per_seed"],
                }
            )
    return pd.DataFrame(rows)


def to_markdown(frame: pd.DataFrame) -> str:
    return frame.to_markdown(index=False, floatfmt=".3f") + "\n"


def evaluate(
    vision_errors_df: pd.DataFrame,
    haptic_errors_df: pd.DataFrame,
    out_dir: Path | str,
    starts: pd.DataFrame | None = None,
) -> dict:
    """The experiment's tables. starts: each (model, seed)'s first-epoch test error (claims.first_epoch_errors)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    errors = pd.concat([f for f in (vision_errors_df, haptic_errors_df) if not f.empty], ignore_index=True)
    errors.to_parquet(out / "errors.parquet", index=False)
    seeds = per_seed(errors, ["model", "split", "unit"])
    if starts is not None and not starts.empty:
        seeds = seeds.merge(starts, on=["model", "seed"], how="left")
    claims = claims_table(seeds)
    overall = with_ci(seeds, ["model", "split", "unit"])
    by_object = with_ci(per_seed(errors, ["model", "split", "unit", "object"]), ["model", "split", "unit", "object"])
    diff = paired_difference(seeds, "proposed (head)", "baseline (none)", ["split", "unit"])
    repro = reproduction_table(overall)
    for name, frame in (
        ("per_seed", seeds),
        ("overall", overall),
        ("per_object", by_object),
        ("paired_difference", diff),
        ("reproduction", repro),
    ):
        frame.to_csv(out / f"{name}.csv", index=False)
        (out / f"{name}.md").write_text(to_markdown(frame))
    claims.to_csv(out / "claims.csv", index=False)
    (out / "claims.md").write_text(claims_markdown(claims))
    summary = {
        "reproduction": repro.to_dict(orient="records"),
        "paired_difference": diff.to_dict(orient="records"),
        "claims": claims.to_dict(orient="records"),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    return summary


def evaluate_experiment(
    vision_latents: list, vision_seeds: list, runs: list[dict], meta: DatasetMetadata, out_dir, figure_stems: dict
) -> dict:
    """runs: [{strategy, seed, predictions, history}]. Writes tables to out_dir and the figures; without
    phase 1 (vision_latents empty: a dataset without snapshots) there is no vision row and no latent PCA."""
    shape_names = meta.shape_names
    vis = vision_errors(vision_latents, vision_seeds, meta)
    hap = haptic_errors(
        [r["predictions"] for r in runs], [r["strategy"] for r in runs], [r["seed"] for r in runs], meta
    )
    summary = evaluate(vis, hap, out_dir, first_epoch_errors(runs))
    errors = pd.concat([f for f in (vis, hap) if not f.empty], ignore_index=True)
    order = [VISION] * bool(vision_latents) + [MODEL_NAMES[s] for s in dict.fromkeys(r["strategy"] for r in runs)]
    if vision_latents:
        figures.latent_pca(vision_latents[0], meta.shape_classes, figure_stems["latent_pca"])
    histories: dict[str, list] = {}
    for r in runs:
        if r["history"] is not None:  # the trees reference has no epochs
            histories.setdefault(MODEL_NAMES[r["strategy"]], []).append(r["history"])
    figures.training_curves(histories, figure_stems["training_curves"])
    figures.error_boxplots(errors, order, figure_stems["error_boxplots"])
    tables = figures.confusion_tables(errors, order, shape_names, figure_stems["shape_confusion"])
    for model, table in tables.items():
        frame = pd.DataFrame(
            table, index=[f"true {s}" for s in shape_names], columns=[f"pred {s}" for s in shape_names]
        )
        frame.to_csv(Path(out_dir) / f"confusion_{RUN_OF.get(model, 'vision')}.csv")  # one file per run
    figures.untrained_results(errors, [m for m in order if m != VISION], figure_stems["untrained"])
    return summary
