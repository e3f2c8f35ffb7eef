"""Is the twin learnable, but not trivially? Summary features + ExtraTrees on held-out sequences."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from sklearn.ensemble import ExtraTreesClassifier, ExtraTreesRegressor
from sklearn.metrics import accuracy_score

from xmodal.core.targets import TARGETS, shape_class


def summary_features(X: np.ndarray) -> np.ndarray:
    """Per-channel mean, std, min, max and the mean of the window's last fifth: (n, 5 * channels)."""
    tail = X[:, -max(1, X.shape[1] // 5) :]
    return np.concatenate([X.mean(1), X.std(1), X.min(1), X.max(1), tail.mean(1)], axis=1)


def check(
    train_path: Path | str,
    test_path: Path | str,
    shape_values: list[float],
    seed: int,
    n_estimators: int,
    out_path: Path | str,
) -> dict:
    train, test = np.load(train_path), np.load(test_path)
    f_train, f_test = summary_features(train["X"]), summary_features(test["X"])
    pos = [TARGETS.index("x_mm"), TARGETS.index("y_mm")]
    shape = TARGETS.index("shape_label")
    cls_train = shape_class(train["y"][:, shape], shape_values)
    cls_test = shape_class(test["y"][:, shape], shape_values)
    clf = ExtraTreesClassifier(n_estimators=n_estimators, random_state=seed, n_jobs=1).fit(f_train, cls_train)
    reg = ExtraTreesRegressor(n_estimators=n_estimators, random_state=seed, n_jobs=1).fit(f_train, train["y"][:, pos])
    pred_pos = reg.predict(f_test)
    mean_guess = train["y"][:, pos].mean(axis=0)
    majority = np.bincount(cls_train, minlength=len(shape_values)).argmax()
    result = {
        "train_windows": int(len(f_train)),
        "test_windows": int(len(f_test)),
        "shape_accuracy": float(accuracy_score(cls_test, clf.predict(f_test))),
        "shape_accuracy_chance": 1.0 / len(shape_values),
        "shape_accuracy_majority": float(np.mean(cls_test == majority)),
        "position_error_mm": float(np.mean(np.linalg.norm(pred_pos - test["y"][:, pos], axis=1))),
        "position_error_mm_mean_guess": float(np.mean(np.linalg.norm(mean_guess - test["y"][:, pos], axis=1))),
    }
    Path(out_path).parent.mkdir(parents=True, exist_ok=True)
    Path(out_path).write_text(json.dumps(result, indent=2))
    return result
