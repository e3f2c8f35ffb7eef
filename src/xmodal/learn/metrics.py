"""Recognition metrics of a model on one split, in physical units (phase 1 and phase 2)."""

from __future__ import annotations

import numpy as np

from xmodal.core import targets as tg
from xmodal.raw.metadata import DatasetMetadata


def recognition_metrics(y_true: np.ndarray, y_pred: np.ndarray, objects: np.ndarray, meta: DatasetMetadata) -> dict:
    """Mean position error (mm), orientation error (deg, spheres excluded) and shape accuracy."""
    sphere = meta.is_sphere(objects)
    errors = tg.target_errors(y_true, y_pred, sphere, meta.shape_values)
    return {
        "n": int(len(y_true)),
        "position_error_mm": float(errors["position_error_mm"].mean()),
        "orientation_error_deg": float(np.nanmean(errors["orientation_error_deg"]))
        if (~sphere).any()
        else float("nan"),
        "shape_accuracy": float(errors["shape_correct"].mean()),
        "shape_correct": int(errors["shape_correct"].sum()),
    }


# A target's validation predictions count as constant when they spread by less than this share of
# the spread of its training labels. A model at the constant-predictor plateau answers its training
# labels' mean to within rounding (a spread far below 1 %); one that learned the target, even
# weakly, spreads its answers over a sizeable part of the labels' range.
COLLAPSE_SPREAD = 0.05


def _spread(values: np.ndarray) -> float:
    """The spread of a target's rows (N, columns): the root of the summed per-column variance."""
    return float(np.sqrt(values.var(axis=0).sum())) if len(values) else 0.0


def collapse_flags(
    y_true: np.ndarray, y_pred: np.ndarray, objects: np.ndarray, fit: np.ndarray, val: np.ndarray, meta: DatasetMetadata
) -> dict[str, bool]:
    """Whether a model answers its validation windows with a constant, per target.

    y_true, y_pred, objects: the train split's windows (physical units); fit, val: the rows the
    model trained on and was selected on. shape: one predicted class for every validation window;
    position and orientation: a prediction spread below COLLAPSE_SPREAD of the training labels'
    spread (orientation over the objects that have one, spheres left out). A target whose training
    labels do not vary (one class, a fixed pose) has nothing to learn and is never flagged."""
    classes = tg.shape_class(y_pred[val, tg.SHAPE], meta.shape_values)
    taught = tg.shape_class(y_true[fit, tg.SHAPE], meta.shape_values)
    flags = {"shape": bool(len(np.unique(taught)) > 1 and len(np.unique(classes)) == 1)}
    sphere = meta.is_sphere(objects)
    for name, columns, rows in (
        ("position", slice(0, 2), np.ones(len(objects), dtype=bool)),
        ("orientation", slice(2, 4), ~sphere),
    ):
        label = _spread(y_true[fit[rows[fit]], columns])
        answer = _spread(y_pred[val[rows[val]], columns])
        flags[name] = bool(label > 0 and rows[val].any() and answer < COLLAPSE_SPREAD * label)
    return flags
