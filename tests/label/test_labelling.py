"""Labelling geometry and label accuracy against the twin's truth."""

import cv2
import numpy as np
import pandas as pd
import pytest

from xmodal.label.audit import angle_error_deg
from xmodal.label.labelling import UnlabelledFrame, label_image, label_snapshots
from xmodal.raw.format import snapshot_shard
from xmodal.raw.metadata import Camera, DatasetObject, read_metadata

PARAMS = {"hsv_lower": [100, 120, 40], "hsv_upper": [130, 255, 255], "min_area_px": 12}
CAMERA = Camera(96, 96, 30.0, 250.0)
PRISM = DatasetObject("p", "box", (60, 30, 20), 0.2)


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
    with pytest.raises(UnlabelledFrame, match="no object found"):
        label_image(np.full((96, 96, 3), 180, np.uint8), PRISM, CAMERA, PARAMS)


def blue(image: np.ndarray, x: int, y: int, w: int, h: int) -> np.ndarray:
    image = image.copy()
    image[y : y + h, x : x + w] = (20, 40, 200)
    return image


@pytest.mark.parametrize(
    "image, reason",
    [
        (np.full((64, 96, 3), 180, np.uint8), "frame is 96x64 px, the camera is 96x96"),
        (np.full((96, 96, 3), (20, 40, 200), np.uint8), "touches the image border"),  # an entirely blue frame
        (blue(blue(np.full((96, 96, 3), 180, np.uint8), 20, 20, 12, 6), 60, 60, 12, 6), "2 blobs"),
        (blue(np.full((96, 96, 3), 180, np.uint8), 30, 30, 7, 7), "times the object's footprint"),
    ],
)
def test_implausible_frames_get_no_label_and_a_reason(image, reason):
    with pytest.raises(UnlabelledFrame, match=reason):
        label_image(image, PRISM, CAMERA, PARAMS)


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
