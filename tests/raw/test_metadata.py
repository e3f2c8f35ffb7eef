"""The typed dataset metadata: both camera directions, lookups by id, errors that name the file."""

import numpy as np
import pytest
import yaml

from helpers.metadata import small_metadata
from xmodal.core.errors import InputError
from xmodal.raw.metadata import Camera, read_metadata


def test_pixels_and_box_coordinates_round_trip():
    camera = Camera(96, 96, 30.0, 250.0)
    xy = np.array([[0.0, 0.0], [30.0, -20.0], [-41.5, 50.0]])
    for plane in (0.0, 12.5):
        assert np.allclose(camera.to_box(camera.to_pixels(xy, plane), plane), xy)
    # the inner floor centre is the image centre; +x is a later column, +y an earlier row
    assert np.allclose(camera.to_pixels(np.zeros(2), 0.0), [47.5, 47.5])
    u, v = camera.to_pixels(np.array([10.0, 10.0]), 0.0)
    assert u > 47.5 and v < 47.5


def test_objects_by_id_and_shape_classes():
    meta = small_metadata({"prism_wood": "box", "sphere_small": "sphere"})
    assert meta.object("sphere_small").is_sphere and not meta.object("prism_wood").is_sphere
    assert meta.is_sphere(np.array(["prism_wood", "sphere_small", "prism_wood"])).tolist() == [False, True, False]
    assert meta.shape_names == ["prism", "cylinder", "large_sphere", "medium_sphere", "small_sphere"]
    assert meta.label_values == sorted(meta.shape_values)
    with pytest.raises(InputError, match="'cube' is not listed in the dataset metadata") as err:
        meta.object("cube", "somewhere/cube")
    assert "somewhere/cube" in str(err.value)


def test_the_twin_metadata_reads_back(tiny_raw):
    meta = read_metadata(tiny_raw / "dataset.yaml")
    assert meta.source == "simulate" and meta.rate_hz == 50 and meta.frame_rate_hz == 10
    assert len(meta.channel_names) == 30 and meta.object_ids == ["prism_wood", "sphere_small"]
    assert meta.camera.width_px == 96 and len(meta.box_inner_mm) == 3


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda m: m.pop("camera"), "lacks the key 'camera'"),
        (lambda m: m.update(format_version=7), "format_version 7 is not 1"),
        (lambda m: m.update(rate_hz=-5), "rate_hz: -5 is less than or equal to the minimum of 0"),
        (lambda m: m.update(frame_rate_hz=True), "frame_rate_hz: True is not of type 'number'"),  # not 1 Hz
        (lambda m: m["objects"][0].pop("geometry"), "objects.0 (prism_wood): geometry and size_mm are required with a"),
        (lambda m: m.pop("frame_rate_hz"), "frame_rate_hz: the camera's frame rate is required"),
        (lambda m: m["objects"][0].update(id="../x"), "objects.0.id: '../x' does not match"),
        (lambda m: m["camera"].update(width_px="96"), "camera.width_px: '96' is not of type 'integer'"),
        (lambda m: m["camera"].update(fovy_deg=0), "camera.fovy_deg: 0 is less than or equal to the minimum of 0"),
        (lambda m: m.update(channels=None), "channels: None is not of type 'array'"),
        (lambda m: m["channels"][6].update(unit="kN"), "channel 'ft_fx' has unit 'kN', expected 'N'"),
        (
            lambda m: m["channels"][6].update(group="wrench"),
            "channel 'ft_fx' has group 'wrench', expected 'force_torque'",
        ),
        (lambda m: m["channels"].append(dict(m["channels"][0])), "'ee_x' is listed twice"),
        (lambda m: m["channels"][0].update(name="../ee"), "channels.0.name: '../ee' does not match"),
        (lambda m: m["box"].update(inner_mm=[87.4, float("nan"), 57.4]), "box.inner_mm[1]: nan is not a finite number"),
    ],
)
def test_malformed_metadata_names_the_file_and_key(tiny_raw, tmp_path, change, message):
    raw = yaml.safe_load((tiny_raw / "dataset.yaml").read_text())
    change(raw)
    path = tmp_path / "dataset.yaml"
    path.write_text(yaml.safe_dump(raw))
    with pytest.raises(InputError) as err:
        read_metadata(path)
    assert message in str(err.value) and str(path) in str(err.value)


def test_a_dataset_may_hold_any_channels(tiny_raw, tmp_path):
    """A subset of the 30 and channels of the lab's own read back in the order dataset.yaml gives."""
    raw = yaml.safe_load((tiny_raw / "dataset.yaml").read_text())
    raw["channels"] = [c for c in raw["channels"] if c["group"] == "force_torque"]
    raw["channels"].append({"name": "gripper_width", "unit": "mm", "group": "gripper"})
    path = tmp_path / "dataset.yaml"
    path.write_text(yaml.safe_dump(raw))
    meta = read_metadata(path)
    assert meta.channel_names == ["ft_fx", "ft_fy", "ft_fz", "ft_tx", "ft_ty", "ft_tz", "gripper_width"]
    assert meta.channel_groups[-1] == ("gripper_width", "gripper")


def test_without_a_camera_no_frame_rate_geometry_or_size_is_asked_for(tiny_raw, tmp_path):
    """Issue 24, item 6: a camera-free dataset lists neither a frame rate nor object sizes (they were
    demanded as placeholders); its labels are then read to one sample outside their table."""
    raw = yaml.safe_load((tiny_raw / "dataset.yaml").read_text())
    raw["camera"] = None
    raw.pop("frame_rate_hz")
    for obj in raw["objects"]:
        obj.pop("size_mm")
    raw["objects"][0].pop("geometry")
    path = tmp_path / "dataset.yaml"
    path.write_text(yaml.safe_dump(raw))
    meta = read_metadata(path)
    assert meta.frame_rate_hz is None and meta.label_period_s == pytest.approx(1 / 50)
    assert meta.objects[0].geometry is None and not meta.objects[0].is_sphere
    assert meta.object("sphere_small").is_sphere  # a sphere still says so: it has no orientation
