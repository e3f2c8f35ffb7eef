"""Audit of the OpenCV labels against simulator truth: error table per object and a figure."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402

from xmodal.core.errors import InputError  # noqa: E402
from xmodal.core.plotting import save_figure  # noqa: E402
from xmodal.ingest.signals import recordings_in  # noqa: E402


def angle_error_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest difference of two orientations defined modulo 180 degrees."""
    return np.abs((np.asarray(a) - np.asarray(b) + 90.0) % 180.0 - 90.0)


def frame_errors(label_path: Path | str, shard: Path | str) -> pd.DataFrame:
    """Per-frame label error of a sequence shard; truth is matched at the frame's timestamp."""
    labels = pd.read_parquet(label_path)
    parts = []
    for rec, lab in labels.groupby("recording"):
        truth_path = Path(shard) / rec / "truth.parquet"
        if not truth_path.is_file():
            raise InputError(truth_path, "the label audit needs simulator truth, which this recording lacks")
        truth = pd.read_parquet(truth_path)
        idx = np.minimum(np.searchsorted(truth["time_s"].to_numpy(), lab["time_s"].to_numpy() - 1e-9), len(truth) - 1)
        parts.append(_errors(lab.reset_index(drop=True), truth.iloc[idx].reset_index(drop=True)))
    out = pd.concat(parts, ignore_index=True)
    out["kind"] = "sequence frame"
    out["object"] = Path(label_path).stem
    return out


def snapshot_errors(label_path: Path | str, shard: Path | str) -> pd.DataFrame:
    labels = pd.read_parquet(label_path)
    if not (Path(shard) / "truth.csv").is_file():
        raise InputError(Path(shard) / "truth.csv", "the label audit needs simulator truth, which this shard lacks")
    truth = pd.read_csv(Path(shard) / "truth.csv").set_index("file").loc[labels["file"]].reset_index()
    out = _errors(labels, truth)
    out["kind"] = "snapshot"
    out["object"] = labels["object"].to_numpy()
    return out


def unlabelled(seq_labels: list, seq_shards: list, snap_labels: list, snap_shards: list) -> dict:
    """How many frames and snapshots the labeller left out as implausible (labelling.MAX_UNLABELLED_SHARE)."""
    frames = sum(len(pd.read_csv(rec / "frames.csv")) for shard in seq_shards for rec in recordings_in(shard))
    snapshots = sum(len(list(Path(shard).glob("*.png"))) for shard in snap_shards)
    return {
        "frames": frames - sum(len(pd.read_parquet(p)) for p in seq_labels),
        "snapshots": snapshots - sum(len(pd.read_parquet(p)) for p in snap_labels),
    }


def _errors(lab: pd.DataFrame, truth: pd.DataFrame) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "position_error_mm": np.hypot(lab["x_mm"] - truth["x_mm"], lab["y_mm"] - truth["y_mm"]),
            "orientation_error_deg": angle_error_deg(lab["theta_deg"], truth["theta_deg"]),
        }
    )


def summarise(errors: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for (kind, obj), grp in errors.groupby(["kind", "object"]):
        row = {"kind": kind, "object": obj, "n": len(grp)}
        for col, name in (("position_error_mm", "pos_mm"), ("orientation_error_deg", "ori_deg")):
            v = grp[col].dropna()
            row.update(
                {
                    f"{name}_mean": v.mean(),
                    f"{name}_median": v.median(),
                    f"{name}_p95": v.quantile(0.95),
                    f"{name}_max": v.max(),
                }
                if len(v)
                else {}
            )
        rows.append(row)
    return pd.DataFrame(rows)


def overall(errors: pd.DataFrame) -> dict:
    out = {}
    for kind, grp in errors.groupby("kind"):
        out[kind] = {
            "n": int(len(grp)),
            "position_error_mm_mean": float(grp["position_error_mm"].mean()),
            "position_error_mm_max": float(grp["position_error_mm"].max()),
            "orientation_error_deg_mean": float(grp["orientation_error_deg"].mean()),
            "orientation_error_deg_max": float(grp["orientation_error_deg"].max()),
        }
    return out


def plot(errors: pd.DataFrame, stem: Path | str) -> None:
    sns.set_theme(style="whitegrid", context="paper")
    fig, axes = plt.subplots(1, 2, figsize=(7.2, 3.4), sharey=True, constrained_layout=True)
    order = sorted(errors["object"].unique())
    for ax, col, label in zip(
        axes, ("position_error_mm", "orientation_error_deg"), ("position error [mm]", "orientation error [deg]")
    ):
        sns.boxplot(data=errors, y="object", x=col, hue="kind", order=order, ax=ax, fliersize=1.5, linewidth=0.7)
        ax.set_xlabel(label)
        ax.set_ylabel("")
    axes[1].get_legend().remove()
    axes[0].legend(title="", fontsize=7, loc="lower right")
    fig.suptitle("OpenCV labels against simulator truth (spheres have no orientation)", fontsize=9)
    save_figure(fig, stem)


def audit(
    seq_labels: list,
    seq_shards: list,
    snap_labels: list,
    snap_shards: list,
    table_csv,
    table_md,
    summary_json,
    figure_stem,
) -> dict:
    parts = [frame_errors(l, s) for l, s in zip(seq_labels, seq_shards)]
    parts += [snapshot_errors(l, s) for l, s in zip(snap_labels, snap_shards)]
    errors = pd.concat(parts, ignore_index=True)
    table = summarise(errors)
    table.to_csv(table_csv, index=False)
    Path(table_md).write_text(table.to_markdown(index=False, floatfmt=".2f") + "\n")
    summary = overall(errors)
    left_out = unlabelled(seq_labels, seq_shards, snap_labels, snap_shards)
    for kind, key in (("sequence frame", "frames"), ("snapshot", "snapshots")):
        if kind in summary:
            summary[kind]["unlabelled"] = left_out[key]
    Path(summary_json).write_text(json.dumps(summary, indent=2))
    plot(errors, figure_stem)
    return summary
