"""Online recognition: 50 Hz samples in, a prediction out at 10 Hz, with the paper's low-pass
filter and a Markov tracker (the paper's future work) on top of the window model.

The window model restarts its LSTM at each window's first step, so a prediction cannot reuse the
previous one's state. Instead the recogniser runs one LSTM state per window still open (a window
opens every 5 samples, so 50 are open at once), advances them all with each new sample, and reads
out the one whose window just completed. Each sample costs one small batched step; no prediction
re-runs 250 steps. The result equals the batch model on the same window.

Bad samples are handled, never raised: a sample with NaN/inf or a missing channel, or whose time
does not increase, is dropped (counted in `rejected`); a gap of more than three sample periods
restarts the windows (no prediction until a full window has arrived again). While samples are
dropped no prediction is emitted, so no output is ever computed from invented data.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from xmodal.core import targets as tg
from xmodal.core.errors import InputError
from xmodal.ingest.scaling import load_scalers, normalise
from xmodal.ingest.signals import MAX_GAP_PERIODS
from xmodal.learn.haptic import load_haptic
from xmodal.learn.model_file import HapticModelInfo
from xmodal.learn.models.haptic import HapticLSTM
from xmodal.learn.models.outputs import N_REGRESSED
from xmodal.online.filters import LowPass, Tracker
from xmodal.raw.metadata import DatasetMetadata


def _sigmoid(x):
    return 1.0 / (1.0 + np.exp(-x))


@dataclass
class Prediction:
    time_s: float
    raw: dict
    lowpass: dict
    tracked: dict


def _as_dict(y: np.ndarray, label_values) -> dict:
    return {
        "x_mm": y[0],
        "y_mm": y[1],
        "sin2t": y[2],
        "cos2t": y[3],
        "theta_deg": float(tg.theta_deg(y[2], y[3])),
        "shape_label": y[4],
        "shape_class": int(tg.shape_class([y[4]], label_values)[0]),
    }


def checked_model(model_path, scalers_path, meta: DatasetMetadata) -> tuple[object, dict, HapticModelInfo]:
    """The phase-2 model, the scalers and the model's description, once the model accepts the dataset and scalers."""
    model, info = load_haptic(model_path)
    if not isinstance(model, HapticLSTM):
        raise InputError(
            model_path, f"holds a {type(model).__name__}: online recognition runs the paper's LSTM (phase 2)"
        )
    scalers = load_scalers(scalers_path)
    info.check_inputs(meta, scalers, scalers_path, model_path)
    return model, scalers, info


class Recognizer:
    """Feed 50 Hz samples with `push`; every `rate_hz / output_hz` samples, once a full window has
    arrived, it returns a Prediction (raw, low-pass and tracked outputs), otherwise None."""

    def __init__(
        self,
        model,
        scalers: dict,
        meta: DatasetMetadata,
        window: int,
        rate_hz: float = 50.0,
        output_hz: float = 10.0,
        channels: Sequence[str] | None = None,
    ):
        state = {k: v.detach().cpu().double().numpy() for k, v in model.state_dict().items()}
        self.mean, self.std = state["input_mean"], state["input_std"]
        self.w1, self.b1 = state["encoder.0.weight"], state["encoder.0.bias"]
        self.w2, self.b2 = state["encoder.2.weight"], state["encoder.2.bias"]
        self.w_ih, self.w_hh, self.bias = state["w_ih"], state["w_hh"], state["bias"]
        self.w_head, self.b_head = state["head.weight"], state["head.bias"]
        self.shape_values = state.get("shape_values")  # the class-loss head: one logit per shape class
        self.hidden = self.w_hh.shape[1]
        self.scalers, self.inner = scalers, meta.box_inner_mm
        self.channels = list(scalers["channels"]) if channels is None else list(channels)  # the model's inputs
        self.label_values = meta.label_values
        self.window, self.rate_hz = window, rate_hz
        self.every = round(rate_hz / output_hz)
        self.slots = -(-window // self.every)
        self.lowpass, self.tracker = LowPass(), Tracker(self.label_values)
        self.rejected = 0
        self.last_time: float | None = None
        self._restart()

    @classmethod
    def from_files(cls, model_path, scalers_path, meta: DatasetMetadata) -> Recognizer:
        """A recogniser for the model's own window, after checking the dataset and scalers fit the model."""
        model, scalers, info = checked_model(model_path, scalers_path, meta)
        return cls(model, scalers, meta, info.window_length, float(meta.rate_hz), channels=info.channels)

    def _restart(self):
        self.count = 0  # samples accepted since the last (re)start
        self.h = np.zeros((self.slots, self.hidden))
        self.c = np.zeros((self.slots, self.hidden))

    def _vector(self, sample) -> np.ndarray | None:
        if isinstance(sample, Mapping):
            if any(name not in sample for name in self.channels):
                return None
            sample = [sample[name] for name in self.channels]
        values = np.asarray(sample, float)
        if values.shape != (len(self.channels),) or not np.isfinite(values).all():
            return None
        return values

    def push(self, time_s: float, sample) -> Prediction | None:
        values = self._vector(sample)
        if values is None or (self.last_time is not None and time_s <= self.last_time):
            self.rejected += 1
            return None
        if self.last_time is not None and time_s - self.last_time > MAX_GAP_PERIODS / self.rate_hz:
            self._restart()
        self.last_time = time_s
        x = (normalise(values[None], self.scalers, self.channels)[0] - self.mean) / self.std
        z = _sigmoid(self.w2 @ np.maximum(self.w1 @ x + self.b1, 0) + self.b2)
        n = self.count
        if (n + self.window) % self.every == 0:  # a window opens at this sample
            slot = (n // self.every) % self.slots
            self.h[slot] = 0.0
            self.c[slot] = 0.0
        gates = (self.w_ih @ z + self.bias)[None] + self.h @ self.w_hh.T
        H = self.hidden
        i, f = _sigmoid(gates[:, :H]), _sigmoid(gates[:, H : 2 * H])
        g, o = np.tanh(gates[:, 2 * H : 3 * H]), _sigmoid(gates[:, 3 * H :])
        self.c = f * self.c + i * g
        self.h = o * _sigmoid(self.c)
        self.count += 1
        if self.count < self.window or self.count % self.every:
            return None
        done = ((self.count - self.window) // self.every) % self.slots  # the window opened `window` samples ago
        y = tg.from_model(self._readout(self.w_head @ self.h[done] + self.b_head)[None], self.inner)[0]
        return Prediction(
            time_s, _as_dict(y, self.label_values), _as_dict(self.lowpass(y), self.label_values), self.tracker.step(y)
        )

    def _readout(self, raw: np.ndarray) -> np.ndarray:
        """The head's output as the five targets (learn.models.outputs.readout, for one window)."""
        if self.shape_values is None:
            return _sigmoid(raw)
        shape = self.shape_values[np.argmax(raw[N_REGRESSED:])]
        return np.append(_sigmoid(raw[:N_REGRESSED]), shape)


def prediction_row(p: Prediction) -> dict:
    return {
        "time_s": p.time_s,
        **{f"raw_{k}": v for k, v in p.raw.items()},
        **{f"lowpass_{k}": v for k, v in p.lowpass.items()},
        **{f"tracked_{k}": v for k, v in p.tracked.items()},
    }


def replay(recognizer: Recognizer, signals, realtime: bool = False) -> list[dict]:
    """Feed a recording's samples in order (optionally at their real rate); one row per prediction."""
    import time

    rows, start = [], time.perf_counter()
    times = signals["time_s"].to_numpy()
    values = signals[recognizer.channels].to_numpy()
    for t, sample in zip(times, values):
        if realtime:
            time.sleep(max(0.0, (t - times[0]) - (time.perf_counter() - start)))
        p = recognizer.push(float(t), sample)
        if p is not None:
            rows.append(prediction_row(p))
    return rows
