"""Recognition metrics on hand-made cases."""

import numpy as np
import pandas as pd
import pytest

from xmodal.core import targets as tg
from xmodal.evaluate.claims import mean_ci as _ci
from xmodal.evaluate.evaluation import paired_difference

VALUES = [0.2, 0.35, 0.5, 0.65, 0.8]


def encode(theta_deg):
    t = np.radians(2 * np.asarray(theta_deg, float))
    return np.sin(t), np.cos(t)


def rows(positions, thetas, shapes):
    s, c = encode(thetas)
    return np.column_stack([np.asarray(positions, float), s, c, shapes])


def test_orientation_error_wraps_at_180_and_excludes_spheres():
    y_true = rows([[0, 0]] * 3, [1.0, 45.0, 10.0], [0.2, 0.35, 0.5])
    y_pred = rows([[0, 0]] * 3, [179.0, 135.0, 80.0], [0.2, 0.35, 0.5])
    err = tg.orientation_error_deg(y_true, y_pred, is_sphere=np.array([False, False, True]))
    assert err[0] == pytest.approx(2.0)
    assert err[1] == pytest.approx(90.0)
    assert np.isnan(err[2])


def test_theta_decoding_round_trips():
    s, c = encode([0.0, 30.0, 90.0, 179.0])
    assert tg.theta_deg(s, c) == pytest.approx([0.0, 30.0, 90.0, 179.0])


def test_position_error_is_euclidean_in_mm():
    y_true = rows([[0, 0], [10, 10]], [0, 0], [0.2, 0.2])
    y_pred = rows([[3, 4], [10, 10]], [0, 0], [0.2, 0.2])
    assert tg.position_error_mm(y_true, y_pred) == pytest.approx([5.0, 0.0])


def test_shape_thresholds_lie_halfway_between_labels():
    assert list(tg.shape_class([0.2, 0.27, 0.28, 0.42, 0.43, 0.6, 0.7, 0.73, 0.9, -1.0], VALUES)) == [
        0,
        0,
        1,
        1,
        2,
        3,
        3,
        4,
        4,
        0,
    ]
    assert tg.shape_class([0.274999], VALUES)[0] == 0 and tg.shape_class([0.275001], VALUES)[0] == 1


def test_target_scaling_round_trips_and_spans_the_sigmoid_range():
    inner = [87.4, 107.4, 57.4]
    y = rows([[43.7, -53.7], [0, 0]], [0, 45], [0.8, 0.2])
    scaled = tg.to_model(y, inner)
    assert scaled.min() >= 0.2 - 1e-6 and scaled.max() <= 0.8 + 1e-6
    assert tg.from_model(scaled, inner) == pytest.approx(y, abs=1e-5)


def test_confidence_interval_across_seeds():
    mean, low, high = _ci(np.array([1.0, 2.0, 3.0]))
    assert mean == 2.0 and low == pytest.approx(2 - 4.303 * 1 / np.sqrt(3), abs=1e-3) and high > 2
    assert _ci(np.array([0.9, 1.0, 1.0]), bounds=(0, 1))[2] == 1.0
    assert np.isnan(_ci(np.array([5.0]))[1])


def test_paired_difference_matches_seeds():
    seeds = pd.DataFrame(
        {
            "model": ["proposed (head)"] * 3 + ["baseline (none)"] * 3,
            "split": "test",
            "unit": "sequence",
            "seed": [0, 1, 2] * 2,
            "n": 10,
            "position_error_mm": [10, 12, 14, 11, 14, 17],
            "orientation_error_deg": [5, 5, 5, 6, 6, 6],
            "shape_accuracy": [0.5] * 6,
        }
    )
    diff = paired_difference(seeds, "proposed (head)", "baseline (none)", ["split", "unit"]).iloc[0]
    assert diff["position_error_mm"] == pytest.approx(-2.0)
    assert diff["orientation_error_deg"] == pytest.approx(-1.0) and diff["shape_accuracy"] == 0.0
