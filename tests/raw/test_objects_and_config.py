import copy

import pytest

from xmodal.config import check_config, selected_objects
from xmodal.core.errors import InputError
from xmodal.raw.objects import parse_objects


def test_object_set_has_paper_classes(objects):
    assert len(objects.ids("train")) == 9
    assert len(objects.ids("untrained")) == 8
    assert sorted(objects.shape_classes.values()) == [0.2, 0.35, 0.5, 0.65, 0.8]
    train_shapes = {objects.get(i).shape for i in objects.ids("train")}
    assert train_shapes == set(objects.shape_classes)
    masses = [objects.get(i).mass_g for i in objects.ids("train")]
    assert min(masses) >= 10 and max(masses) <= 220


def test_bad_object_entry_names_it():
    raw = {
        "shape_classes": {"prism": 0.2},
        "objects": [{"id": "a", "shape": "cube", "geometry": "box", "size_mm": [1, 1, 1], "mass_g": 1}],
    }
    with pytest.raises(InputError, match=r"objects\[0\].*cube"):
        parse_objects(raw, "objects.yaml")


@pytest.mark.parametrize(
    "path, value, key",
    [
        (("windows", "length"), 5000, "windows.length"),
        (("simulation", "frame_rate_hz"), 7, "simulation.frame_rate_hz"),
        (("normalise", "low"), 0.9, "normalise"),
        (("data", "objects"), ["no_such_object"], "data.objects"),
        (("data", "objects"), ["u_sphere_small"], "data.objects"),
    ],
)
def test_config_cross_checks_name_the_key(config, objects, path, value, key):
    bad = copy.deepcopy(config)
    bad[path[0]][path[1]] = value
    with pytest.raises(InputError, match=key.replace(".", r"\.")):
        check_config(bad, objects)


def test_paper_config_passes(config, quick_config, objects):
    check_config(config, objects)
    check_config(quick_config, objects)
    assert selected_objects(quick_config, objects, "untrained") == ["u_sphere_medium"]


def test_a_lab_lists_only_what_it_knows_of_its_objects(config, objects):
    """Issue 24, item 6: without a camera or the twin, geometry, size, mass and friction were demanded
    as placeholders, and shape classes needed made-up values in [0, 1]. Now the shape class is all an
    object needs; the twin refuses, when the DAG starts, an object it cannot simulate."""
    raw = {
        "shape_classes": ["mug", "ball", "block"],  # names only: values spread over 0.2-0.8 in this order
        "objects": [
            {"id": "mug_1", "set": "train", "shape": "mug"},
            {"id": "ball_1", "set": "train", "shape": "ball", "geometry": "sphere"},  # no orientation
            {"id": "block_1", "set": "untrained", "shape": "block", "geometry": "box", "size_mm": [40, 20, 10]},
        ],
    }
    lab = parse_objects(raw, "lab.yaml")
    assert lab.shape_classes == {"mug": 0.2, "ball": 0.5, "block": 0.8}
    assert lab.get("mug_1").geometry is None and lab.get("mug_1").mass_g is None
    assert lab.get("ball_1").is_sphere and not lab.get("mug_1").is_sphere
    assert lab.get("mug_1").missing_for_twin() == ["geometry", "size_mm", "mass_g"]
    assert objects.get("prism_wood").missing_for_twin() == []
    with pytest.raises(InputError, match=r"objects\[0\].*size_mm needs the object's geometry"):
        parse_objects({"shape_classes": ["mug"], "objects": [{"id": "m", "shape": "mug", "size_mm": [1]}]}, "x")
    with pytest.raises(InputError, match="shape_classes must list distinct names"):
        parse_objects({"shape_classes": ["mug", "mug"], "objects": []}, "x")
    simulated = copy.deepcopy(config)
    simulated["data"]["objects"] = ["mug_1"]
    with pytest.raises(InputError, match=r"data.objects_file.*'mug_1' lacks \['geometry', 'size_mm', 'mass_g'\]"):
        check_config(simulated, lab)
