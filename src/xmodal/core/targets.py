"""Targets in physical units <-> the [0.2, 0.8] range the sigmoid heads predict; recognition metrics."""

from __future__ import annotations

import numpy as np

LOW, HIGH = 0.2, 0.8


def to_model(y: np.ndarray, inner_mm: list[float]) -> np.ndarray:
    """Positions span the inner box, orientation components span [-1, 1]; all map into [0.2, 0.8]."""
    y = np.asarray(y, dtype=np.float64)
    out = np.empty_like(y)
    half = np.asarray(inner_mm[:2]) / 2
    mid, span = (LOW + HIGH) / 2, (HIGH - LOW) / 2
    out[:, :2] = mid + span * y[:, :2] / half
    out[:, 2:4] = mid + span * y[:, 2:4]
    out[:, 4] = y[:, 4]
    return out.astype(np.float32)


def from_model(p: np.ndarray, inner_mm: list[float]) -> np.ndarray:
    p = np.asarray(p, dtype=np.float64)
    out = np.empty_like(p)
    half = np.asarray(inner_mm[:2]) / 2
    mid, span = (LOW + HIGH) / 2, (HIGH - LOW) / 2
    out[:, :2] = (p[:, :2] - mid) / span * half
    out[:, 2:4] = (p[:, 2:4] - mid) / span
    out[:, 4] = p[:, 4]
    return out


def position_error_mm(y_true: np.ndarray, y_pred: np.ndarray) -> np.ndarray:
    return np.linalg.norm(np.asarray(y_pred)[:, :2] - np.asarray(y_true)[:, :2], axis=1)


def theta_deg(sin2t: np.ndarray, cos2t: np.ndarray) -> np.ndarray:
    """Long-edge angle in [0, 180) from its (sin 2θ, cos 2θ) encoding."""
    return np.degrees(np.arctan2(sin2t, cos2t)) / 2 % 180.0


def orientation_error_deg(y_true: np.ndarray, y_pred: np.ndarray, is_sphere: np.ndarray) -> np.ndarray:
    """Angle difference modulo 180 degrees; NaN for spheres, which have no orientation."""
    t = theta_deg(y_true[:, 2], y_true[:, 3])
    p = theta_deg(y_pred[:, 2], y_pred[:, 3])
    err = np.abs((p - t + 90.0) % 180.0 - 90.0)
    return np.where(is_sphere, np.nan, err)


def shape_class(shape: np.ndarray, label_values: list[float]) -> np.ndarray:
    """Index of the shape class; thresholds lie halfway between neighbouring label values."""
    values = np.sort(np.asarray(label_values, dtype=float))
    thresholds = (values[1:] + values[:-1]) / 2
    return np.searchsorted(thresholds, np.asarray(shape, dtype=float))


def shape_names(shape_classes: dict[str, float]) -> list[str]:
    """Class names in the order of their label values, the order shape_class() indexes."""
    return [name for name, _ in sorted(shape_classes.items(), key=lambda item: item[1])]


TARGETS = ["x_mm", "y_mm", "sin2t", "cos2t", "shape_label"]
SHAPE = TARGETS.index("shape_label")


def target_errors(y_true: np.ndarray, y_pred: np.ndarray, is_sphere: np.ndarray, label_values: list[float]) -> dict:
    """Per-sample errors in physical units: position (mm), orientation (deg, NaN for spheres), shape class."""
    true_cls, pred_cls = shape_class(y_true[:, 4], label_values), shape_class(y_pred[:, 4], label_values)
    return {
        "position_error_mm": position_error_mm(y_true, y_pred),
        "orientation_error_deg": orientation_error_deg(y_true, y_pred, is_sphere),
        "shape_true": true_cls,
        "shape_pred": pred_cls,
        "shape_correct": (true_cls == pred_cls).astype(float),
    }
