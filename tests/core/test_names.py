"""Names that become paths cannot leave their folder, wherever they enter."""

from pathlib import Path

import pytest
import yaml

from xmodal.core.errors import InputError
from xmodal.core.names import check_name, inside
from xmodal.raw.objects import parse_objects

GOOD_OBJECT = {"id": "cube", "shape": "prism", "geometry": "box", "size_mm": [60, 30, 20], "mass_g": 50}


@pytest.mark.parametrize("name", ["..", ".", "../x", "a/b", "", ".hidden", "-flag", "a b", "abc\n", None, 3])
def test_unsafe_names_are_refused(name):
    with pytest.raises(InputError, match="may hold only"):
        check_name(name, "recording name", "recordings.yaml")


@pytest.mark.parametrize("name", ["train-prism_wood-000", "run_1.5", "A"])
def test_ordinary_names_pass(name):
    assert check_name(name, "recording name", "recordings.yaml") == name


def test_a_path_outside_its_root_is_refused(tmp_path):
    assert inside(tmp_path, tmp_path / "a/b", "here") == tmp_path / "a/b"
    with pytest.raises(InputError, match="would lie outside"):
        inside(tmp_path / "out", tmp_path / "out/../../x", "recordings.yaml")


@pytest.mark.parametrize(
    "change, message",
    [
        ({"id": "../../../x"}, "object id '../../../x' may hold only"),
        ({"id": "a.b"}, "object id 'a.b' may hold only"),
        ({"mass_g": True}, "mass_g must be a finite number, got True"),  # left out is fine: only the twin needs it
        ({"mass_g": "heavy"}, "mass_g must be a finite number"),
        ({"mass_g": float("nan")}, "mass_g must be a finite number"),
        ({"size_mm": [60, True, 20]}, "size_mm must be a finite number"),
    ],
)
def test_objects_files_name_the_entry_and_key(change, message):
    raw = {"shape_classes": {"prism": 0.2}, "objects": [{**GOOD_OBJECT, **change}]}
    if change.get("mass_g", 0) is None:
        del raw["objects"][0]["mass_g"]
    with pytest.raises(InputError, match="objects\\[0\\]") as err:
        parse_objects(raw, "lab-objects.yaml")
    assert message in str(err.value) and "lab-objects.yaml" in str(err.value)


def test_the_project_objects_file_passes():
    raw = yaml.safe_load((Path(__file__).resolve().parents[2] / "config/objects.yaml").read_text())
    assert len(parse_objects(raw).objects) == 17
