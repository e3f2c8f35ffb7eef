"""Recognition metrics in physical units, shared by phase 1, phase 2 and evaluation."""

from __future__ import annotations

import numpy as np

from xmodal.core import targets as tg


def recognition_metrics(y_true: np.ndarray, y_pred: np.ndarray, objects: np.ndarray, meta_objects: dict, shape_values: list) -> dict:
    """Position (mm), orientation (deg, spheres excluded) and shape accuracy, in physical units."""
    sphere = np.array([meta_objects[o]["geometry"] == "sphere" for o in objects])
    pos = tg.position_error_mm(y_true, y_pred)
    ori = tg.orientation_error_deg(y_true, y_pred, sphere)
    correct = tg.shape_class(y_true[:, 4], shape_values) == tg.shape_class(y_pred[:, 4], shape_values)
    return {
        "n": int(len(y_true)),
        "position_error_mm": float(pos.mean()),
        "orientation_error_deg": float(np.nanmean(ori)) if (~sphere).any() else float("nan"),
        "shape_accuracy": float(correct.mean()),
        "shape_correct": int(correct.sum()),
    }
