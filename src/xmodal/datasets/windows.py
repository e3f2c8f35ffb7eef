"""Training-ready datasets: sliding windows over sequences, and the snapshot image set."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from xmodal.core.errors import InputError
from xmodal.core.targets import TARGETS
from xmodal.ingest.scaling import normalise

log = logging.getLogger("xmodal.datasets.windows")


def window_starts(n_steps: int, length: int, stride: int) -> np.ndarray:
    return np.arange(0, n_steps - length + 1, stride)


def labels_at(labels: pd.DataFrame, times: np.ndarray, frame_period: float, where: str) -> np.ndarray:
    """Targets (n, 5) at `times`, linearly interpolated between the labelled frames.

    Orientation is interpolated on (sin 2θ, cos 2θ) and put back on the unit circle, so 179° and
    1° meet at 0°, not at 90°. Times more than one frame period outside the frames are an error.
    """
    t = labels["time_s"].to_numpy()
    if times.min() < t[0] - frame_period or times.max() > t[-1] + frame_period:
        raise InputError(
            where,
            f"window targets at {times.min():.2f}-{times.max():.2f} s "
            f"fall outside the recording's labels ({t[0]:.2f}-{t[-1]:.2f} s, from its camera frames or label table)",
        )
    out = np.stack([np.interp(times, t, labels[c].to_numpy()) for c in TARGETS], axis=1)
    norm = np.hypot(out[:, 2], out[:, 3])
    turn = norm > 1e-9
    out[turn, 2:4] /= norm[turn, None]
    return out


def make_windows(
    signal_paths: list,
    label_paths: list,
    scalers: dict,
    length: int,
    stride: int,
    label_period_s: float,
    out_path: Path | str,
) -> dict:
    """Slice every sequence into windows of `length` steps every `stride` steps; the target of a
    window is the label at its last step, read at most `label_period_s` outside the labels (the
    metadata's label_period_s). Signals are normalised with the training-split scalers."""
    channels = list(scalers["channels"])  # the dataset's, in its order
    xs, ys, recs, objs, ends = [], [], [], [], []
    seen: dict[str, str] = {}
    for sig_path, lab_path in zip(signal_paths, label_paths):
        signals = pd.read_parquet(sig_path)
        labels = pd.read_parquet(lab_path)
        object_id = Path(sig_path).stem
        for rec, sig in signals.groupby("recording", sort=True):
            if rec in seen:
                raise InputError(
                    sig["source"].iloc[0],
                    f"recording name {rec!r} is also used by {seen[rec]}: names must be unique in a split",
                )
            seen[rec] = sig["source"].iloc[0]
            starts = window_starts(len(sig), length, stride)
            if len(starts) == 0:
                raise InputError(
                    sig["source"].iloc[0],
                    f"{len(sig)} steps at the model rate is shorter than one window ({length} steps)",
                )
            values = normalise(sig[channels].to_numpy(), scalers).astype(np.float32)
            end_steps = starts + length - 1
            rec_labels = labels[labels["recording"] == rec]
            if rec_labels.empty:
                raise InputError(lab_path, f"no labels for recording {rec}")
            ys.append(labels_at(rec_labels, sig["time_s"].to_numpy()[end_steps], label_period_s, f"{lab_path} ({rec})"))
            xs.append(np.stack([values[s : s + length] for s in starts]))
            recs += [rec] * len(starts)
            objs += [object_id] * len(starts)
            ends.append(end_steps)
    data = {
        "X": np.concatenate(xs),
        "y": np.concatenate(ys).astype(np.float32),
        "recording": np.array(recs),
        "object": np.array(objs),
        "end_step": np.concatenate(ends),
        "channels": np.array(channels),
        "targets": np.array(TARGETS),
    }
    Path(out_path).parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out_path, **data)
    log.info("%s: %d windows of %d steps from %d recordings", out_path, len(data["X"]), length, len(set(recs)))
    return data
