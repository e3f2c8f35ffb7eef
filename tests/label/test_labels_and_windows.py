"""Labelling geometry, label accuracy against truth, window slicing and target interpolation."""

import json

import cv2
import numpy as np
import pandas as pd
import pytest

from xmodal.core.channels import CHANNEL_NAMES
from xmodal.core.targets import TARGETS
from xmodal.datasets.windows import labels_at, make_windows, window_starts
from xmodal.ingest.scaling import fit_scalers, normalise
from xmodal.label.audit import angle_error_deg
from xmodal.label.labelling import label_image, label_snapshots
from xmodal.raw.format import snapshot_shard
from xmodal.raw.metadata import Camera, DatasetObject, read_metadata

PARAMS = {"hsv_lower": [100, 120, 40], "hsv_upper": [130, 255, 255], "min_area_px": 12}
CAMERA = Camera(96, 96, 30.0, 250.0)
PRISM = DatasetObject("p", "box", (60, 30, 20), 0.2)


def test_paper_windowing_gives_16_windows_per_sequence():
    assert len(window_starts(1000, 250, 50)) == 16
    assert len(window_starts(1000, 250, 50)) * 72 == 1152
    assert window_starts(249, 250, 50).size == 0


def test_centre_pixel_maps_to_box_centre_and_axes_point_the_documented_way():
    centre = (CAMERA.width_px - 1) / 2
    assert CAMERA.to_box(np.array([centre, centre]), 0.0)[0] == pytest.approx([0, 0])
    right, up = CAMERA.to_box(np.array([[centre + 10, centre], [centre, centre - 10]]), 0.0)
    assert right[0] > 0 and right[1] == pytest.approx(0)
    assert up[1] > 0 and up[0] == pytest.approx(0)


def test_drawn_rectangle_is_labelled_at_its_place_and_angle():
    image = np.full((96, 96, 3), (200, 160, 110), np.uint8)
    # a 60 x 30 mm prism at (10, -5) mm, long edge at 30 degrees, drawn on the z = h/2 plane
    f, depth = CAMERA.focal_px, CAMERA.height_mm - 10
    c = 47.5
    box = cv2.boxPoints(((c + 10 * f / depth, c + 5 * f / depth), (60 * f / depth, 30 * f / depth), -30.0))
    cv2.fillPoly(image, [np.round(box).astype(np.int32)], (25, 55, 215))
    label = label_image(image, PRISM, CAMERA, PARAMS)
    assert label["x_mm"] == pytest.approx(10, abs=1.0) and label["y_mm"] == pytest.approx(-5, abs=1.0)
    assert angle_error_deg(label["theta_deg"], 30.0) < 3.0
    assert label["sin2t"] ** 2 + label["cos2t"] ** 2 == pytest.approx(1)


def test_image_without_object_is_not_labelled():
    assert label_image(np.full((96, 96, 3), 180, np.uint8), PRISM, CAMERA, PARAMS) is None


def test_twin_snapshot_labels_match_truth(tiny_raw, tmp_path):
    meta = read_metadata(tiny_raw / "dataset.yaml")
    for oid in ("prism_wood", "sphere_small"):
        shard = snapshot_shard(tiny_raw, "train", oid)
        labels = label_snapshots(shard, meta, oid, PARAMS, tmp_path / f"{oid}.parquet")
        truth = pd.read_csv(shard / "truth.csv")
        assert np.hypot(labels["x_mm"] - truth["x_mm"], labels["y_mm"] - truth["y_mm"]).max() < 2.0
        if oid == "sphere_small":
            assert (labels[["sin2t", "cos2t"]] == 0).all().all()
        else:
            assert angle_error_deg(labels["theta_deg"], truth["theta_deg"]).max() < 3.0


def test_angle_error_wraps_at_180():
    assert angle_error_deg(179.0, 1.0) == pytest.approx(2.0)
    assert angle_error_deg(90.0, 0.0) == pytest.approx(90.0)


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


def test_scalers_map_training_range_to_paper_interval(tmp_path):
    table = pd.DataFrame(np.random.default_rng(0).normal(size=(50, 30)), columns=CHANNEL_NAMES)
    table.to_parquet(tmp_path / "a.parquet")
    scalers = fit_scalers([tmp_path / "a.parquet"], tmp_path / "s.json", 0.2, 0.8)
    scaled = normalise(table.to_numpy(), scalers)
    assert scaled.min(axis=0) == pytest.approx(np.full(30, 0.2)) and scaled.max(axis=0) == pytest.approx(
        np.full(30, 0.8)
    )
    assert json.loads((tmp_path / "s.json").read_text())["low"] == 0.2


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
        [tmp_path / "obj.parquet"], [tmp_path / "obj_labels.parquet"], scalers, 100, 50, 10, tmp_path / "w.npz"
    )
    assert data["X"].shape == (7, 100, 30)
    assert np.array_equal(data["end_step"], np.arange(99, 400, 50))
    assert data["y"][:, 0] == pytest.approx(time[data["end_step"]] * 10, abs=1e-4)
