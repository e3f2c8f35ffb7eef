"""Min-max scalers fitted on the training split, and the normalisation every consumer applies."""

from __future__ import annotations

import json
import logging
import math
from pathlib import Path

import numpy as np
import pandas as pd

from xmodal.core.channels import TIME_COLUMN
from xmodal.core.errors import InputError
from xmodal.ingest.signals import SHARD_COLUMNS

log = logging.getLogger("xmodal.ingest.scaling")
SPIKE_SHARE = 0.02


def fit_scalers(train_paths: list[Path | str], out_path: Path | str, low: float, high: float) -> dict:
    """Per-channel min and max over the training split only; saved for every later stage. The channels
    are the ingested tables' own (the dataset's, in its order)."""
    tables = [pd.read_parquet(path) for path in train_paths]
    channels = [c for c in tables[0].columns if c not in (*SHARD_COLUMNS, TIME_COLUMN)]
    values = np.concatenate([table[channels].to_numpy() for table in tables])
    mins, maxs = values.min(axis=0), values.max(axis=0)
    warn_about_ranges(channels, values, mins, maxs, low)
    scalers = {
        "low": low,
        "high": high,
        "channels": {c: {"min": float(a), "max": float(b)} for c, a, b in zip(channels, mins, maxs)},
    }
    Path(out_path).write_text(json.dumps(scalers, indent=2))
    return scalers


def warn_about_ranges(
    channels: list[str], values: np.ndarray, mins: np.ndarray, maxs: np.ndarray, low: float
) -> list[str]:
    """Log the channels whose training range is degenerate; the scaling itself stays the paper's min-max.

    A constant channel maps to `low` everywhere (it carries nothing): the message says what the models
    will see, since "it reads low" leaves a user guessing. A channel whose central 98 % of
    samples spans under 2 % of its full range is dominated by a few spikes: min-max then squeezes
    everything else into a sliver near one end, so the log names it for the user to inspect.
    """
    warned = []
    central = np.percentile(values, 99, axis=0) - np.percentile(values, 1, axis=0)
    for name, lo, hi, mid in zip(channels, mins, maxs, central):
        if hi <= lo:
            warned.append(
                f"channel {name} is constant ({lo:g}) over the training split: scaled, it reads the lower bound "
                f"of the scaling range (normalise.low, {low:g}) in every window, so the models get no "
                "information from it"
            )
        elif mid < SPIKE_SHARE * (hi - lo):
            warned.append(
                f"channel {name}: 98 % of the training samples span {mid:.3g} of its range {hi - lo:.3g} "
                f"(a few spikes set the min-max scaling)"
            )
    for message in warned:
        log.warning(message)
    return warned


def load_scalers(path: Path | str) -> dict:
    """scalers.json, checked: low < high and a finite min and max for each channel it lists."""
    path = Path(path)
    try:
        scalers = json.loads(path.read_text())
        low, high, channels = float(scalers["low"]), float(scalers["high"]), scalers["channels"]
        ranges = {str(c): (float(r["min"]), float(r["max"])) for c, r in channels.items()}
    except FileNotFoundError as err:
        raise InputError(path, "scalers file is missing") from err
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise InputError(path, f"is not a scalers file with low, high and min/max for each channel ({err!r})") from err
    if not ranges:
        raise InputError(path, "scalers list no channel")
    if not low < high or not all(math.isfinite(v) for r in ranges.values() for v in r):
        raise InputError(path, "scalers need low < high and finite channel ranges")
    return scalers


def normalise(values: np.ndarray, scalers: dict, channels: list[str] | None = None) -> np.ndarray:
    """Min-max scale (n, channels) raw values into [low, high] of the training split (not clipped).
    `channels` names the columns of `values` (None: the scalers' channels, in their order)."""
    channels = list(scalers["channels"]) if channels is None else channels
    lo = np.array([scalers["channels"][c]["min"] for c in channels])
    hi = np.array([scalers["channels"][c]["max"] for c in channels])
    span = np.where(hi > lo, hi - lo, 1.0)
    return scalers["low"] + (values - lo) / span * (scalers["high"] - scalers["low"])
