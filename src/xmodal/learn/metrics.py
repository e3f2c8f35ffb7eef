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
