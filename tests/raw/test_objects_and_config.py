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
