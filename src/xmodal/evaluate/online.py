"""Online recognition on recorded test sequences: raw against low-pass against tracked, and the
paper-style tracking and snapshot figures."""

from __future__ import annotations

import functools
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from xmodal.core import targets as tg  # noqa: E402
from xmodal.core.plotting import save_figure  # noqa: E402
from xmodal.core.targets import TARGETS  # noqa: E402
from xmodal.datasets.windows import labels_at  # noqa: E402
from xmodal.ingest.signals import recordings_in  # noqa: E402
from xmodal.online.recogniser import Recognizer, checked_model, replay  # noqa: E402
from xmodal.raw.format import read_image  # noqa: E402
from xmodal.raw.metadata import DatasetMetadata  # noqa: E402

OUTPUTS = ("raw", "lowpass", "tracked")
SHAPE_COLOURS = ["tab:red", "tab:orange", "tab:green", "tab:blue", "tab:purple"]


def track_recordings(make_recognizer, shards: list, label_paths: list, meta: DatasetMetadata) -> pd.DataFrame:
    """Replay every recording of the shards; join each 10 Hz prediction with the label at its time."""
    period = meta.label_period_s
    parts = []
    for shard, label_path in zip(shards, label_paths):
        shard = Path(shard)
        labels = pd.read_parquet(label_path)
        for rec in recordings_in(shard):
            signals = pd.read_parquet(rec / "signals.parquet")
            table = pd.DataFrame(replay(make_recognizer(), signals))
            truth = labels_at(
                labels[labels["recording"] == rec.name], table["time_s"].to_numpy(), period, str(label_path)
            )
            for i, col in enumerate(TARGETS):
                table[f"true_{col}"] = truth[:, i]
            table["recording"], table["object"], table["split"] = rec.name, shard.name, shard.parent.name
            table["sphere"] = meta.object(shard.name, shard).is_sphere
            parts.append(table)
    return pd.concat(parts, ignore_index=True)


def errors(tracks: pd.DataFrame, label_values: list) -> pd.DataFrame:
    true = tracks[[f"true_{c}" for c in TARGETS]].to_numpy()
    rows = []
    for out in OUTPUTS:
        pred = tracks[[f"{out}_{c}" for c in TARGETS]].to_numpy()
        errs = tg.target_errors(true, pred, tracks["sphere"].to_numpy(), label_values)
        rows.append(
            pd.DataFrame(
                {
                    "split": tracks["split"],
                    "object": tracks["object"],
                    "output": out,
                    **{k: errs[k] for k in ("position_error_mm", "orientation_error_deg", "shape_correct")},
                }
            )
        )
    return pd.concat(rows, ignore_index=True)


def error_table(errs: pd.DataFrame) -> pd.DataFrame:
    errs = errs.assign(objects=np.where(errs["split"] == "untrained", "untrained", "trained (test)"))
    return (
        errs.groupby(["objects", "output"], sort=False)
        .agg(
            predictions=("position_error_mm", "size"),
            position_error_mm=("position_error_mm", "mean"),
            orientation_error_deg=("orientation_error_deg", "mean"),
            shape_accuracy=("shape_correct", "mean"),
        )
        .reset_index()
    )


def _tracking_row(axes, rec: pd.DataFrame, steps: int, title: str):
    rec = rec.iloc[:steps]
    t = rec["time_s"].to_numpy() - rec["time_s"].iloc[0]
    styles = {"raw": dict(lw=0.6, alpha=0.6), "lowpass": dict(lw=1.0), "tracked": dict(lw=1.4)}
    axes[0].plot(t, rec["true_x_mm"], "k", lw=1.6, label="truth x")
    axes[0].plot(t, rec["true_y_mm"], "k--", lw=1.6, label="truth y")
    theta_true = tg.theta_deg(rec["true_sin2t"].to_numpy(), rec["true_cos2t"].to_numpy())
    if not rec["sphere"].iloc[0]:
        axes[1].plot(t, theta_true, "k", lw=1.6, label="truth")
    axes[2].plot(t, rec["true_shape_label"], "k", lw=1.6, label="truth")
    for out, style in styles.items():
        axes[0].plot(t, rec[f"{out}_x_mm"], label=f"{out} x", **style)
        axes[0].plot(t, rec[f"{out}_y_mm"], ls="--", **style)
        if not rec["sphere"].iloc[0]:
            axes[1].plot(t, rec[f"{out}_theta_deg"], label=out, **style)
        axes[2].plot(t, rec[f"{out}_shape_label"], label=out, **style)
    axes[0].set_ylabel(f"{title}\nposition [mm]", fontsize=7)
    axes[1].set_ylabel("orientation [deg]" if not rec["sphere"].iloc[0] else "sphere: none", fontsize=7)
    axes[2].set_ylabel("shape label", fontsize=7)
    axes[2].set_ylim(0.1, 0.9)


def tracking_figure(tracks: pd.DataFrame, recordings: list[str], steps: int, stem) -> None:
    fig, axes = plt.subplots(
        len(recordings), 3, figsize=(9.0, 2.0 * len(recordings) + 0.6), squeeze=False, constrained_layout=True
    )
    for row, name in zip(axes, recordings):
        rec = tracks[tracks["recording"] == name]
        _tracking_row(row, rec, steps, rec["object"].iloc[0])
    for ax in axes[-1]:
        ax.set_xlabel("time [s] (10 Hz)")
    axes[0, 1].legend(fontsize=6, loc="upper right")
    axes[0, 0].legend(fontsize=5, ncol=2, loc="upper right")
    fig.suptitle(
        f"Online recognition over {steps} predictions ({steps / 10:.0f} s at 10 Hz): truth, raw, low-pass, tracked",
        fontsize=8,
    )
    save_figure(fig, stem, dpi=170)


def snapshot_figure(tracks: pd.DataFrame, sequences_root, recordings: list[str], meta: DatasetMetadata, stem) -> None:
    """Camera frames with an arrow per prediction: colour = shape, direction = orientation, start = position."""
    names = meta.shape_names
    fig, axes = plt.subplots(
        1, len(recordings), figsize=(2.0 * len(recordings), 2.4), constrained_layout=True, squeeze=False
    )
    for ax, name in zip(axes[0], recordings):
        rec = tracks[tracks["recording"] == name]
        p = rec.iloc[len(rec) // 2]
        frames = pd.read_csv(Path(sequences_root) / p["split"] / p["object"] / name / "frames.csv")
        k = int(np.argmin(np.abs(frames["time_s"].to_numpy() - p["time_s"])))
        ax.imshow(read_image(Path(sequences_root) / p["split"] / p["object"] / name / frames["file"].iloc[k]))
        start = meta.camera.to_pixels(np.array([p["tracked_x_mm"], p["tracked_y_mm"]]), 0.0)
        theta = np.radians(p["tracked_theta_deg"])
        length = 14.0
        ax.annotate(
            "",
            xy=(start[0] + length * np.cos(theta), start[1] - length * np.sin(theta)),
            xytext=tuple(start),
            arrowprops=dict(arrowstyle="-|>", color=SHAPE_COLOURS[int(p["tracked_shape_class"]) % 5], lw=2),
        )
        ax.set_title(f"{p['object']}\npred: {names[int(p['tracked_shape_class'])]}", fontsize=6)
        ax.axis("off")
    fig.suptitle("Tracked predictions: arrow colour = shape,\ndirection = orientation, tail = position", fontsize=6)
    save_figure(fig, stem)


def evaluate_online(
    model_path,
    scalers_path,
    meta: DatasetMetadata,
    shards: list,
    label_paths: list,
    sequences_root,
    tracks_out,
    table_csv,
    table_md,
    trained_stem,
    untrained_stem,
    snapshot_stem,
    steps: int = 150,
) -> pd.DataFrame:
    model, scalers, info = checked_model(model_path, scalers_path, meta)
    recogniser = functools.partial(Recognizer, model, scalers, meta, info.window_length, float(meta.rate_hz))
    tracks = track_recordings(recogniser, shards, label_paths, meta)
    tracks.to_parquet(tracks_out, index=False)
    table = error_table(errors(tracks, meta.label_values))
    table.to_csv(table_csv, index=False)
    Path(table_md).write_text(table.to_markdown(index=False, floatfmt=".3f") + "\n")
    trained = tracks[tracks["split"] == "test"]
    cylinders = [r for r in trained["recording"].unique() if "cylinder" in r] or list(trained["recording"].unique())
    tracking_figure(tracks, cylinders[:1], steps, trained_stem)
    untrained = tracks[tracks["split"] == "untrained"]
    first_per_object = untrained.groupby("object")["recording"].first().tolist() or cylinders[:1]
    tracking_figure(tracks, first_per_object, steps, untrained_stem)
    snapshot_figure(tracks, sequences_root, first_per_object[:6], meta, snapshot_stem)
    return table
