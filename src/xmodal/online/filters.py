"""Filters on top of the window model's predictions: the paper's low-pass filter and a Markov tracker."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from filterpy.discrete_bayes import update as bayes_update
from filterpy.kalman import KalmanFilter
from scipy.stats import chi2

from xmodal.core import targets as tg

LOWPASS_WEIGHTS = (0.4, 0.3, 0.2, 0.1)  # the paper's filter: y~(t) = .4 y(t) + .3 y~(t-1) + .2 y~(t-2) + .1 y~(t-3)


class LowPass:
    """The paper's fixed low-pass filter; before three outputs exist, the first one fills the past."""

    def __init__(self):
        self.past: list[np.ndarray] = []

    def __call__(self, y: np.ndarray) -> np.ndarray:
        y = np.asarray(y, float)
        if not self.past:
            self.past = [y.copy()] * 3
        out = LOWPASS_WEIGHTS[0] * y + sum(w * p for w, p in zip(LOWPASS_WEIGHTS[1:], self.past))
        self.past = [out] + self.past[:2]
        return out


class GatedKalman:
    """Random-walk Kalman filter with innovation gating: a measurement whose Mahalanobis distance
    exceeds the chi-square gate is treated as an outlier and skipped (the prediction stands).
    After `patience` rejections in a row the state has really moved (the object slid to another
    wall), so the filter restarts at the measurement instead of staying stuck."""

    def __init__(
        self, dim: int, process_std: float, measurement_std: float, gate_probability: float = 0.99, patience: int = 2
    ):
        self.kf = KalmanFilter(dim_x=dim, dim_z=dim)
        self.kf.F = np.eye(dim)
        self.kf.H = np.eye(dim)
        self.kf.Q = np.eye(dim) * process_std**2
        self.kf.R = np.eye(dim) * measurement_std**2
        self.gate = chi2.ppf(gate_probability, dim)
        self.patience, self.rejected_in_row = patience, 0
        self.started = False

    def step(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
        z = np.asarray(z, float)
        if not self.started or self.rejected_in_row >= self.patience:
            self.kf.x = z.copy()
            self.kf.P = self.kf.R.copy()
            self.started, self.rejected_in_row = True, 0
            return self.kf.x.copy(), np.sqrt(np.diag(self.kf.P)), True
        self.kf.predict()
        residual = z - self.kf.H @ self.kf.x
        S = self.kf.H @ self.kf.P @ self.kf.H.T + self.kf.R
        accepted = float(residual @ np.linalg.solve(S, residual)) <= self.gate
        if accepted:
            self.kf.update(z)
            self.rejected_in_row = 0
        else:
            self.rejected_in_row += 1
        return self.kf.x.copy(), np.sqrt(np.diag(self.kf.P)), accepted


class ShapeFilter:
    """Discrete Bayes filter over the shape classes with a sticky transition model. The likelihood
    of each class is a Gaussian of the raw shape output around the class's label value, mixed with
    a small uniform term so that one wild output cannot wipe out a well-supported class."""

    def __init__(self, label_values: list[float], stay: float = 0.98, spread: float = 0.075, outlier: float = 0.05):
        self.values = np.sort(np.asarray(label_values, float))
        k = len(self.values)
        self.transition = np.full((k, k), (1 - stay) / (k - 1))
        np.fill_diagonal(self.transition, stay)
        self.spread, self.outlier = spread, outlier
        self.belief = np.full(k, 1.0 / k)

    def step(self, shape_output: float) -> np.ndarray:
        prior = self.transition.T @ self.belief
        gaussian = np.exp(-0.5 * ((shape_output - self.values) / self.spread) ** 2)
        likelihood = (1 - self.outlier) * gaussian + self.outlier
        self.belief = bayes_update(likelihood, prior)
        return self.belief.copy()


@dataclass
class Tracker:
    """The paper's future-work Markov tracker: position and orientation Kalman filters with outlier
    gating (orientation on (sin 2θ, cos 2θ), so 179° and 1° are neighbours) and a shape Bayes filter."""

    label_values: list[float]
    position_process_mm: float = 10.0  # objects slide wall to wall within a second
    position_measurement_mm: float = 8.0
    orientation_process: float = 0.3
    orientation_measurement: float = 0.4
    position: GatedKalman = field(init=False)
    orientation: GatedKalman = field(init=False)
    shape: ShapeFilter = field(init=False)

    def __post_init__(self):
        self.position = GatedKalman(2, self.position_process_mm, self.position_measurement_mm)
        self.orientation = GatedKalman(2, self.orientation_process, self.orientation_measurement)
        self.shape = ShapeFilter(self.label_values)

    def step(self, y: np.ndarray) -> dict:
        pos, pos_std, pos_ok = self.position.step(y[:2])
        ori, ori_std, ori_ok = self.orientation.step(y[2:4])
        belief = self.shape.step(y[4])
        best = int(np.argmax(belief))
        return {
            "x_mm": pos[0],
            "y_mm": pos[1],
            "x_std_mm": pos_std[0],
            "y_std_mm": pos_std[1],
            "position_accepted": pos_ok,
            "sin2t": ori[0],
            "cos2t": ori[1],
            "theta_deg": float(tg.theta_deg(ori[0], ori[1])),
            "orientation_std": float(ori_std.mean()),
            "orientation_accepted": ori_ok,
            "shape_class": best,
            "shape_label": float(self.shape.values[best]),
            "shape_probability": float(belief[best]),
        }
