"""Window slicing and the interpolation of targets between labelled frames."""

import numpy as np
import pandas as pd
import pytest

from xmodal.core.channels import CHANNEL_NAMES
from xmodal.core.targets import TARGETS
from xmodal.datasets.windows import labels_at, make_windows, window_starts
from xmodal.ingest.scaling import fit_scalers


def test_paper_windowing_gives_16_windows_per_sequence():
    assert len(window_starts(1000, 250, 50)) == 16
    assert len(window_starts(1000, 250, 50)) * 72 == 1152
    assert window_starts(249, 250, 50).size == 0


def test_orientation_targets_interpolate_across_the_wrap():
    labels = pd.DataFrame(
        {
            "time_s": [0.0, 0.1],
            "x_mm": [0.0, 10.0],
            "y_mm": [0.0, 0.0],
            "sin2t": np.sin(np.radians([358.0, 2.0])),
            "cos2t": np.cos(np.radians([358.0, 2.0])),
            "shape_label": [0.2, 0.2],
        }
    )
    y = labels_at(labels, np.array([0.05]), 0.1, "test")[0]
    assert y[TARGETS.index("x_mm")] == pytest.approx(5.0)
    assert y[TARGETS.index("sin2t")] == pytest.approx(0.0, abs=1e-9) and y[TARGETS.index("cos2t")] == pytest.approx(1.0)


def test_window_target_is_the_label_at_its_last_step(tmp_path):
    steps = 400
    time = np.arange(steps) / 50
    signals = pd.DataFrame(
        {"recording": "r", "source": "raw/r/signals.parquet", "step": np.arange(steps), "time_s": time}
    )
    for c in CHANNEL_NAMES:
        signals[c] = np.sin(time)
    frames = np.arange(4, steps, 5)
    labels = pd.DataFrame(
        {
            "recording": "r",
            "time_s": time[frames],
            "x_mm": time[frames] * 10,
            "y_mm": 0.0,
            "sin2t": 0.0,
            "cos2t": 1.0,
            "shape_label": 0.5,
        }
    )
    signals.to_parquet(tmp_path / "obj.parquet")
    labels.to_parquet(tmp_path / "obj_labels.parquet")
    scalers = fit_scalers([tmp_path / "obj.parquet"], tmp_path / "s.json", 0.2, 0.8)
    data = make_windows(
        [tmp_path / "obj.parquet"], [tmp_path / "obj_labels.parquet"], scalers, 100, 50, 0.1, tmp_path / "w.npz"
    )
    assert data["X"].shape == (7, 100, 30)
    assert np.array_equal(data["end_step"], np.arange(99, 400, 50))
    assert data["y"][:, 0] == pytest.approx(time[data["end_step"]] * 10, abs=1e-4)
