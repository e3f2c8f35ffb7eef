"""Config overrides from the command line get the schema's types; NaN and infinity are refused."""

import math

import pytest
import yaml

from helpers.workflow import REPO
from xmodal.config import check_finite_config, check_integers, typed_overrides
from xmodal.core.errors import InputError

SCHEMA = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())


def test_nested_command_line_strings_become_the_numbers_the_schema_wants():
    # what `--config windows='{length: 100, stride: 50}' learning='{phase1: {alpha: 0.5}}'` gives Snakemake
    given = {
        "windows": {"length": "100", "stride": "50"},
        "learning": {"phase1": {"alpha": "0.5", "patience": "null"}},
        "include_ablations_in_paper": "true",
        "dataset": "twin",
    }
    typed = typed_overrides(given, SCHEMA)
    assert typed["windows"] == {"length": 100, "stride": 50}
    assert typed["learning"]["phase1"] == {"alpha": 0.5, "patience": None}
    assert typed["include_ablations_in_paper"] is True and typed["dataset"] == "twin"


@pytest.mark.parametrize("value", ["100.5", "many", "true"])
def test_a_string_that_is_not_the_wanted_type_is_left_for_the_schema_to_refuse(value):
    assert typed_overrides({"windows": {"length": value}}, SCHEMA)["windows"]["length"] == value


def test_nan_and_infinity_are_refused_naming_the_key():
    check_finite_config({"learning": {"phase1": {"alpha": 0.25}}})
    for bad in (math.nan, math.inf):
        with pytest.raises(InputError, match="learning.phase1.alpha"):
            check_finite_config({"learning": {"phase1": {"alpha": bad}}})


def test_a_whole_float_where_an_integer_belongs_is_refused_naming_the_key():
    """Issue 24: `windows.length: 100.0` passed the schema and failed later as a missing L100.0_S50."""
    schema = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())
    config = yaml.safe_load((REPO / "config/config.yaml").read_text())
    check_integers(config, schema)
    config["windows"]["length"] = 100.0
    with pytest.raises(InputError, match=r"config: windows.length.*100.0 is not an integer"):
        check_integers(config, schema)


@pytest.mark.parametrize(
    "given, expected",
    [
        ({"learning": {"phase1": {"lr": "1e-3"}}}, 0.001),  # YAML 1.1 would keep this a string
        ({"learning": {"phase1": {"epochs": "010"}}}, 10),  # not octal 8
        ({"learning": {"phase1": {"epochs": "1:30"}}}, "1:30"),  # not sexagesimal 90: left for the schema
    ],
)
def test_numbers_are_read_as_decimal_text(given, expected):
    phase1 = typed_overrides(given, SCHEMA)["learning"]["phase1"]
    assert list(phase1.values()) == [expected]


def test_a_number_where_a_name_belongs_becomes_the_name():
    assert typed_overrides({"dataset": 123}, SCHEMA)["dataset"] == "123"


def test_vision_is_decided_from_the_data_once_they_are_there_in_the_pointers_version(tmp_path):
    """path: the folder decides. dvc: before the pull, or when the pointer is newer than the pulled
    copy, phase 1 is assumed (the workflow checks after the pull); the twin always has vision."""
    import os

    from xmodal.config import has_vision

    raw = tmp_path / "raw/lab"
    (raw / "sequences/train/cube/train-cube-000").mkdir(parents=True)
    (raw / "sequences/train/cube/train-cube-000/labels.csv").write_text("time_s,x_mm,y_mm,theta_deg\n")
    assert has_vision("simulate", raw) and has_vision("dvc", raw)  # not pulled yet: no dataset.yaml
    (raw / "dataset.yaml").write_text("name: lab\n")
    pointer = raw.with_name("lab.dvc")
    pointer.write_text("outs: []\n")
    os.utime(pointer, (1_000, 1_000))
    assert not has_vision("path", raw) and not has_vision("dvc", raw)  # labelled by a table
    os.utime(pointer, None)  # a git pull brought a newer pointer
    os.utime(raw / "dataset.yaml", (1_000, 1_000))
    assert has_vision("dvc", raw) and not has_vision("path", raw)


def test_too_few_training_sequences_are_refused_when_the_dag_starts(tmp_path):
    """Issue 'real logs, second pass', item 5: phase 2 holds one training sequence per object out, so
    an object with one is refused before any job, naming it and its count, not in train_haptic."""
    from xmodal.config import check_training_sequences

    raw = tmp_path / "lab"
    for obj, recordings in (("cube", 1), ("ball", 2)):
        for k in range(recordings):
            (raw / f"sequences/train/{obj}/train-{obj}-{k:03d}").mkdir(parents=True)
    (raw / "sequences/train/cube/.hidden").mkdir()  # not a recording
    with pytest.raises(InputError, match=r"sequences/train.*at least two training sequences.*\{'cube': 1\}"):
        check_training_sequences(raw, ["cube", "ball"])
    check_training_sequences(raw, ["ball"])
