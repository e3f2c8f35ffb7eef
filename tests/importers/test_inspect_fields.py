"""Issue 'Real logs, third pass', items 7 and 9: a misspelt message field is named with the type's own
fields when the mapping is checked against the bag's definitions, and `xmodal inspect` flags a type
the bag does not define, shows how far header stamps lie from the receive clock, and prints a CSV
time column's span on span_s's clock beside its raw first value. Each runs the command line on a
small bag written with rosbags' writers (tests/helpers/lab_layouts.py)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from helpers.lab_layouts import (
    OBJECTS_FILE,
    POSES,
    T0_NS,
    ati_text,
    header,
    store,
    unnamed_joints,
    vicon_custom,
    vio_pose,
    write_bag,
)
from xmodal.cli import main


def run_import(root, log, mapping: dict, capsys, command: str = "import-rosbag") -> tuple[int, str]:
    """`xmodal import-rosbag` (or import-csv) of one recording of `log` with `mapping`: (status, stderr)."""
    (root / "mapping.yaml").write_text(yaml.safe_dump(mapping))
    sequence = {"split": "train", "object": "prism_wood", "path": log.name, "pose": POSES[0]}
    recordings = {"name": "lab", "objects_file": str(OBJECTS_FILE), "sequences": [sequence]}
    (root / "recordings.yaml").write_text(yaml.safe_dump(recordings))
    capsys.readouterr()
    status = main(
        [command, "--mapping", str(root / "mapping.yaml"), "--recordings", str(root / "recordings.yaml")]
        + ["--out", str(root / "raw")]
    )
    return status, capsys.readouterr().err


def no_message_read(monkeypatch) -> None:
    """The mapping's fields are to be checked against the definitions, before any message is decoded."""

    def fail(*args, **kwargs):
        raise AssertionError("a message was read before the mapping was checked against the definitions")

    monkeypatch.setattr("xmodal.importers.rosbag.read_signals", fail)


# --- item 7: a misspelt message field ------------------------------------------------------------


def test_a_misspelt_field_names_the_type_where_it_failed_and_that_types_fields(tmp_path, capsys, monkeypatch):
    log, mapping, *_ = vio_pose(tmp_path)
    mapping["topics"]["/vio/pose"]["fields"]["ee_x"]["field"] = "transform.translaton.x"
    no_message_read(monkeypatch)
    status, err = run_import(tmp_path, log, mapping, capsys)
    assert status == 1
    assert err.startswith(  # the import adds the recording it was at
        f"xmodal: bad input: {log}: topic '/vio/pose' (geometry_msgs/msg/TransformStamped), channel(s) ee_x: "
        "field 'transform.translaton.x' (in mapping.yaml) fails at 'translaton': geometry_msgs/msg/Transform "
        "has no field 'translaton'; its fields are translation, rotation"
    )
    assert "__msg__" not in err and "attribute" not in err  # not rosbags' class name
    assert not (tmp_path / "raw").exists()


def test_every_wrong_field_and_missing_topic_is_named_in_one_error(tmp_path, capsys, monkeypatch):
    """A mapping's wrong fields (a typo, a path ending at a message, a quaternion that is none) and a
    topic the bag lacks: one error names them all, each with its channels."""
    log, mapping, *_ = vio_pose(tmp_path)
    pose = mapping["topics"]["/vio/pose"]
    pose["fields"]["ee_x"]["field"] = "transform.translaton.x"
    pose["fields"]["ee_z"]["field"] = "transform.translation"  # a Vector3, not a number
    pose["quaternion"]["field"] = "transform.translation"
    mapping["topics"]["/ft"] = {"type": "geometry_msgs/msg/WrenchStamped", "fields": {"ft_fz": "wrench.force.z"}}
    no_message_read(monkeypatch)
    status, err = run_import(tmp_path, log, mapping, capsys)
    assert status == 1 and err.count("\n") == 1 and f"{log}: 4 problems: (1) " in err
    assert "channel(s) ee_x: field 'transform.translaton.x' (in mapping.yaml) fails at 'translaton'" in err
    assert (
        "channel(s) ee_z: field 'transform.translation' (in mapping.yaml) is a geometry_msgs/msg/Vector3, "
        "not a number (its fields are x, y, z)" in err
    )
    assert (
        "channel(s) ee_yaw, ee_pitch, ee_roll: field 'transform.translation' (in mapping.yaml) is a "
        "geometry_msgs/msg/Vector3, not a quaternion with x, y, z, w" in err
    )
    assert "topic '/ft' (named in mapping.yaml) is not in the bag" in err


@pytest.mark.parametrize(
    "path, words",
    [
        (
            "positon[0]",
            "fails at 'positon[0]': sensor_msgs/msg/JointState has no field 'positon'; "
            "its fields are header, name, position, velocity, effort",
        ),
        ("header.stmp.sec", "fails at 'stmp': std_msgs/msg/Header has no field 'stmp'; its fields are seq, stamp,"),
        ("position.x", "fails at 'x': the field before it is a float64[], which has no fields"),
        ("position", "is a float64[], not a number"),
        ("header[0]", "fails at 'header[0]': header is a std_msgs/msg/Header, not an array to select from"),
    ],
    ids=["typo_before_a_selection", "typo_in_a_nested_type", "field_of_an_array", "array_for_a_scalar", "index"],
)
def test_a_wrong_path_through_a_joint_state_says_where_it_fails(tmp_path, capsys, monkeypatch, path, words):
    log, mapping, *_ = unnamed_joints(tmp_path)
    mapping["topics"]["/PSM1/measured_js"]["fields"]["q_0"] = path
    no_message_read(monkeypatch)
    status, err = run_import(tmp_path, log, mapping, capsys)
    assert status == 1
    assert f"topic '/PSM1/measured_js' (sensor_msgs/msg/JointState), channel(s) q_0: field {path!r}" in err
    assert words in err


def test_a_misspelt_stamp_field_and_a_type_given_by_the_mapping_are_checked_too(tmp_path, capsys, monkeypatch):
    """A custom type the bag lacks, defined by the mapping's message_definitions, and `stamp: {field}`."""
    log, mapping, *_ = vicon_custom(tmp_path)
    topic = mapping["topics"]["/vicon/box/box"]
    topic["fields"]["ee_x"] = "x_tans"
    topic["stamp"] = {"field": "frame_numbr"}
    no_message_read(monkeypatch)
    status, err = run_import(tmp_path, log, mapping, capsys)
    assert status == 1 and "2 problems" in err
    fields = "subject_name, segment_name, x_trans, y_trans, z_trans, x_rot, y_rot, z_rot, w, frame_number"
    assert "channel(s) ee_x: field 'x_tans' (in mapping.yaml) fails at 'x_tans': vicon_msgs/msg/Position " in err
    assert f"has no field 'x_tans'; its fields are {fields}" in err
    assert "topic '/vicon/box/box' (vicon_msgs/msg/Position), stamp: field 'frame_numbr' (in mapping.yaml)" in err


def test_stamp_header_on_a_type_without_one_is_named_with_the_mapping(tmp_path, capsys, monkeypatch):
    log, mapping, *_ = vicon_custom(tmp_path)
    mapping["topics"]["/vicon/box/box"]["stamp"] = "header"
    no_message_read(monkeypatch)
    status, err = run_import(tmp_path, log, mapping, capsys)
    assert status == 1
    assert "the type has no header, so 'stamp: header' (in mapping.yaml) cannot apply; its fields are subject" in err


def test_a_csv_logs_misspelt_column_names_the_columns(tmp_path, capsys):
    """Already so before this issue: kept."""
    log, mapping, *_ = ati_text(tmp_path)
    mapping["columns"]["ft_fx"] = "fxx"
    status, err = run_import(tmp_path, log, mapping, capsys, "import-csv")
    assert status == 1
    assert "column 'fxx' (channel(s) ft_fx) is missing; the file has ['t', 'fx', 'fy'," in err


# --- item 9: what inspect prints -----------------------------------------------------------------


def inspect_output(log, capsys) -> str:
    capsys.readouterr()
    assert main(["inspect", str(log)]) == 0
    return capsys.readouterr().out


def test_inspect_flags_a_type_the_bag_holds_no_definition_of(tmp_path, capsys):
    log, *_ = vicon_custom(tmp_path)
    out = inspect_output(log, capsys)
    row = next(line for line in out.splitlines() if "/vicon/box/box" in line)
    assert (
        "the bag holds no definition of vicon_msgs/msg/Position: a mapping needs it under message_definitions "
        "(docs/import.md)" in row
    )
    assert [cell.strip() for cell in row.split("|")][3] == "1000"  # its messages are still counted


def test_inspect_shows_how_far_header_stamps_run_from_the_receive_clock(tmp_path, capsys):
    """vio_pose: the estimator stamps a year before the bag's clock, and messages arrive 2 ms later."""
    from xmodal.importers.inspect import inspect_log

    log, *_ = vio_pose(tmp_path)
    out = inspect_output(log, capsys)
    assert "header stamps run 31536000.002 s behind the receive clock (median of 300 messages; spread 0.000 s)" in out
    row = inspect_log(log).iloc[0]
    assert row["stamp_minus_receive_s"] == pytest.approx(-31536000.002, abs=1e-6)


def test_inspect_reads_a_bounded_number_of_messages_per_topic(tmp_path, capsys, monkeypatch):
    """1000 JointState messages: all are counted, the first 300 decoded for their stamps and names."""
    from rosbags.highlevel import AnyReader

    from xmodal.importers.inspect import STAMP_SAMPLE, inspect_log

    log, *_ = unnamed_joints(tmp_path)
    decoded = []
    deserialize = AnyReader.deserialize
    monkeypatch.setattr(AnyReader, "deserialize", lambda self, *a: decoded.append(1) or deserialize(self, *a))
    row = inspect_log(log).iloc[0]
    assert row["messages"] == 1000 and len(decoded) == STAMP_SAMPLE == 300
    # the first message arrives 0.1 ms after its stamp, every later one at it
    assert row["stamp_minus_receive_s"] == 0.0 and "header stamps agree with the receive clock to 1 ms" in row["notes"]


def test_inspect_says_where_header_stamps_are_unset(tmp_path, capsys):
    types = store(False)
    wrench = types.types["geometry_msgs/msg/Wrench"](
        force=types.types["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=1.0),
        torque=types.types["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
    )
    unset = types.types["geometry_msgs/msg/WrenchStamped"](header=header(types, 0, False), wrench=wrench)
    log = tmp_path / "ft"
    write_bag(
        log, False, types, {"/ft": ("geometry_msgs/msg/WrenchStamped", [(T0_NS + k * 10**7, unset) for k in range(20)])}
    )
    out = inspect_output(log, capsys)
    assert "20 of 20 header stamps read are zero (unset): use stamp: receive" in out


def test_inspect_prints_a_csv_time_columns_span_on_the_span_s_clock_beside_its_raw_start(tmp_path, capsys):
    """A logger whose time column starts at 0.095 s: span_s counts from the first row, 0 - 175.5 s."""
    from xmodal.importers.inspect import inspect_log

    log = tmp_path / "log.csv"
    t = 0.095 + 0.01 * np.arange(17551)
    np.savetxt(log, np.column_stack([t, np.sin(t)]), delimiter=",", fmt="%.6f", header="t,fx", comments="")
    table = inspect_log(log).set_index("column")
    assert table.loc["t", "span_from_first_row"] == "0 – 175.500" and table.loc["t", "first_raw"] == 0.095
    assert (table.loc["t", "min"], table.loc["t", "max"]) == (0.095, pytest.approx(175.595))  # the raw range
    assert table.loc["fx", "span_from_first_row"] == ""  # no time candidate
    lines = inspect_output(log, capsys).splitlines()
    heading = [cell.strip() for cell in lines[1].split("|")]
    time_row = [cell.strip() for line in lines if line.startswith("| t ") for cell in line.split("|")]
    spans = heading.index("span_from_first_row")
    assert time_row[spans : spans + 2] == ["0 – 175.500", "0.095"] and heading[spans + 1] == "first_raw"
