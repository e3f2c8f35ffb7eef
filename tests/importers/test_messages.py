"""What the import and the workflow say (issue 'Real logs, third pass', items 4, 5 and 8): a gap placed
on the clock a user cuts spans on and printed above its limit, an angle split across ±180° named with
the centre_deg that joins it, constant channels said once for the whole import, a constant channel's
scaling said in words, and why a dataset has no phase 1."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from helpers.lab_layouts import OBJECTS_FILE, POSES, RIG, T0_NS, YEAR_NS, header, import_layout, quat, store, write_bag
from xmodal.cli import main
from xmodal.raw.format import sequence_shard

SPLITS = ("train", "train", "train", "test")


def recordings_file(root: Path, logs: list[str], parts: list[dict] | None = None) -> Path:
    """One fixed-pose recording of prism_wood per log (or per part of one log), split as SPLITS."""
    parts = parts or [{}] * len(logs)
    sequences = [
        {"split": split, "object": "prism_wood", "path": log, "pose": pose, **part}
        for split, pose, log, part in zip(SPLITS, POSES, logs, parts)
    ]
    path = root / "recordings.yaml"
    path.write_text(yaml.safe_dump({"name": "lab", "objects_file": str(OBJECTS_FILE), "sequences": sequences}))
    return path


def run_import(command: str, root: Path, mapping: dict, recordings: Path) -> int:
    (root / "mapping.yaml").write_text(yaml.safe_dump(mapping))
    args = ["--mapping", str(root / "mapping.yaml"), "--recordings", str(recordings), "--out", str(root / "raw")]
    return main([command, *args])


def warnings(caplog) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]


# --- item 4: a gap on the receive clock, printed above its limit ---------------------------------


def test_a_gap_is_placed_on_the_bags_receive_clock_and_prints_above_max_gap_s(tmp_path, capsys):
    """A force/torque driver stamps its headers on a clock 1.4 years behind the bag's and falls silent
    for 0.10000014 s after 5.153 s: the old message read `gap of 0.100 s after -43542827.476 s`."""
    types = store(True)
    vector = types.types["geometry_msgs/msg/Vector3"]
    gap_ns = 100_000_140
    before = [k * 10_000_000 for k in range(516)] + [5_153_000_000]  # 100 Hz, then one at 5.153 s
    after = [5_153_000_000 + gap_ns + k * 10_000_000 for k in range(300)]
    behind_ns = YEAR_NS + 12_006_827 * 10**9  # the driver's clock
    messages = []
    for t_ns in before + after:
        wrench = types.types["geometry_msgs/msg/Wrench"](
            force=vector(x=1.0 + t_ns / 1e9, y=0.5, z=9.0 - t_ns / 1e10), torque=vector(x=0.01, y=t_ns / 1e11, z=0.0)
        )
        msg = types.types["geometry_msgs/msg/WrenchStamped"](
            header=header(types, T0_NS + t_ns - behind_ns, True), wrench=wrench
        )
        messages.append((T0_NS + t_ns + 2_000_000, msg))  # received 2 ms after its (other) clock ticks
    write_bag(tmp_path / "ft.bag", True, types, {"/ft": ("geometry_msgs/msg/WrenchStamped", messages)})
    mapping = {
        **RIG,
        "topics": {
            "/ft": {
                "type": "geometry_msgs/WrenchStamped",
                "fields": {"ft_fx": "wrench.force.x", "ft_fz": "wrench.force.z", "ft_ty": "wrench.torque.y"},
            }
        },
    }
    assert run_import("import-rosbag", tmp_path, mapping, recordings_file(tmp_path, ["ft.bag"])) == 1
    message = capsys.readouterr().err
    print(message)
    assert (
        "ft.bag: topic '/ft': gap of 0.1000001 s in its timestamps after 5.153 s on the bag's receive clock" in message
    )
    assert "longer than max_gap_s (0.1 s)" in message and "-435428" not in message  # not on the header clock


def test_a_gap_in_a_csv_log_is_placed_from_its_first_row(tmp_path, capsys):
    """The logger's clock starts at 1234.5 s; the gap, 0.1004 s after 2.5 s, is told from the first row."""
    t = np.concatenate([np.arange(0.0, 2.5005, 0.01), 2.5 + 0.1004 + np.arange(0.0, 2.0, 0.01)])
    table = pd.DataFrame({"t": 1234.5 + t, "fx": 1.0 + t, "fz": 9.0 + 0.1 * np.sin(t)})
    table.to_csv(tmp_path / "ft.csv", index=False, float_format="%.6f")
    mapping = {**RIG, "time": {"column": "t"}, "columns": {"ft_fx": "fx", "ft_fz": "fz"}}
    assert run_import("import-csv", tmp_path, mapping, recordings_file(tmp_path, ["ft.csv"])) == 1
    message = capsys.readouterr().err
    print(message)
    assert "column 't': gap of 0.1004 s in its timestamps after 2.500 s from the log's first row" in message
    assert "max_gap_s (0.1 s)" in message


def test_a_gap_prints_with_the_digits_that_set_it_above_the_limit():
    from xmodal.importers.series import printed_above

    assert printed_above(0.10000014, 0.1) == "0.1000001"
    assert printed_above(0.3104, 0.1) == "0.310"  # three decimals when they do
    assert printed_above(1.0006, 1.0) == "1.001"  # rounded up is above too
    just_above = float(np.nextafter(0.1, 1.0))
    assert printed_above(just_above, 0.1) == repr(just_above)  # beyond 15 decimals: every digit


# --- item 5: an angle split across ±180° ----------------------------------------------------------


def write_ft_log(path: Path, yaw_deg: float, fy: float | None = None) -> None:
    """3 s of a force/torque logger at 250 Hz with the hand's quaternion (pointing down, turned by yaw,
    drifting ±1° about it); fy: a force axis stuck at that value (else it varies)."""
    t = np.arange(0.0, 3.0, 0.004)
    q = np.array([quat(a) for a in yaw_deg + (t - 1.5) / 1.5])
    force = np.column_stack([1.0 + 0.1 * t, np.full_like(t, fy) if fy is not None else 0.2 * np.sin(t), 9.0 + 0 * t])
    force[:, 2] += 0.05 * np.cos(3 * t)
    columns = ["time", "fx", "fy", "fz", "qx", "qy", "qz", "qw"]
    pd.DataFrame(np.column_stack([t, force, q]), columns=columns).to_csv(path, index=False, float_format="%.9f")


def ft_mapping(centre_deg: list[float] | None) -> dict:
    quaternion = {"columns": ["qx", "qy", "qz", "qw"], "channels": ["ee_yaw", "ee_pitch", "ee_roll"]}
    if centre_deg is not None:
        quaternion["centre_deg"] = centre_deg
    return {
        **RIG,
        "time": {"column": "time"},
        "columns": {"ft_fx": "fx", "ft_fy": "fy", "ft_fz": "fz"},
        "quaternion": quaternion,
    }


def import_yaws(root: Path, yaws: list[float], centre_deg, caplog, fys=(None,) * 4) -> list[str]:
    root.mkdir()
    logs = [f"run{k}.csv" for k in range(len(yaws))]
    for log, yaw, fy in zip(logs, yaws, fys):
        write_ft_log(root / log, yaw, fy)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="xmodal"):
        assert run_import("import-csv", root, ft_mapping(centre_deg), recordings_file(root, logs)) == 0
    return warnings(caplog)


def test_a_yaw_on_both_sides_of_180_is_warned_once_with_the_centre_deg_to_set(tmp_path, caplog):
    """The hand's roll has its centre_deg, its yaw none: yaws of 174, 167 and 172° in train and 191.5°
    (read -168.5°) in test come out a turn apart. One line for the channel, with the mapping's fix;
    with that fix, no line and one cluster."""
    yaws = [174.0, 167.0, 172.0, 191.5]
    lines = [line for line in import_yaws(tmp_path / "a", yaws, [0, 0, 180], caplog) if "180°" in line]
    print("\n".join(lines))
    assert len(lines) == 1, lines
    assert str(tmp_path / "a/mapping.yaml") in lines[0]
    assert "channel ee_yaw lies on both sides of ±180° over the recordings, a turn apart" in lines[0]
    assert "at 167.0 to 174.0° in 3 (train-prism_wood-000, train-prism_wood-001, train-prism_wood-002)" in lines[0]
    assert "and at -168.5° in 1 (test-prism_wood-000)" in lines[0]
    assert "add centre_deg: [180, 0, 180] to the quaternion feed of ee_yaw, ee_pitch, ee_roll" in lines[0]

    lines = [line for line in import_yaws(tmp_path / "b", yaws, [180, 0, 180], caplog) if "180°" in line]
    assert lines == []
    shard = sequence_shard(tmp_path / "b/raw", "train", "prism_wood")
    medians = [np.median(pd.read_parquet(p / "signals.parquet")["ee_yaw"]) for p in sorted(shard.iterdir())]
    test = sequence_shard(tmp_path / "b/raw", "test", "prism_wood") / "test-prism_wood-000"
    medians.append(np.median(pd.read_parquet(test / "signals.parquet")["ee_yaw"]))
    assert np.allclose(medians, yaws, atol=0.05), medians


def test_angles_far_from_180_and_a_full_turn_are_not_warned(tmp_path, caplog):
    far = import_yaws(tmp_path / "far", [10.0, 40.0, -30.0, 80.0], [0, 0, 180], caplog)
    assert not [line for line in far if "180°" in line], far
    # yaws all round the circle: no centre makes them contiguous, nothing to suggest
    round_the_circle = import_yaws(tmp_path / "round", [0.0, 100.0, -100.0, 179.0], [0, 0, 180], caplog)
    assert not [line for line in round_the_circle if "180°" in line], round_the_circle


def test_a_yaw_logged_as_a_plain_number_across_180_is_warned(tmp_path, caplog):
    root = tmp_path
    logs = []
    for k, yaw in enumerate([178.0, 176.0, -179.0, -177.0]):
        t = np.arange(0.0, 3.0, 0.004)
        table = pd.DataFrame({"time": t, "fx": 1.0 + t, "yaw": yaw + 0.5 * np.sin(t)})
        table.to_csv(root / f"run{k}.csv", index=False)
        logs.append(f"run{k}.csv")
    mapping = {**RIG, "time": {"column": "time"}, "columns": {"ft_fx": "fx", "ee_yaw": "yaw"}}
    with caplog.at_level(logging.WARNING, logger="xmodal"):
        assert run_import("import-csv", root, mapping, recordings_file(root, logs)) == 0
    lines = [line for line in warnings(caplog) if "180°" in line]
    print("\n".join(lines))
    assert len(lines) == 1 and "channel ee_yaw lies on both sides of ±180°" in lines[0]
    assert "fed as a plain number" in lines[0] and "with 180 for this angle in its centre_deg" in lines[0]


# --- item 8: warnings once per channel, in words ---------------------------------------------------


@pytest.mark.parametrize(
    "layout, said, count, where, line",
    [
        # the ATI text log: five force/torque axes that never move, over four recordings (once 20 lines)
        (
            "ati_text",
            "is constant",
            5,
            "recordings.yaml",
            "channel ft_fy is constant (-0.2) over 4 of 4 recordings",
        ),
        # the ROS 2 Int32 trials: two 10 Hz topics over four recordings (once eight lines), under the mapping
        (
            "int32_trials",
            "interpolated up",
            2,
            "mapping.yaml",
            "topic '/force' runs at 10.0 Hz and is interpolated up to 50 Hz in 4 of 4 recordings",
        ),
    ],
)
def test_a_fact_about_many_recordings_is_warned_once_for_the_whole_import(
    tmp_path, caplog, layout, said, count, where, line
):
    """The layouts of tests/helpers/lab_layouts.py: one line per channel or source, naming a few
    recordings and counting the rest."""
    with caplog.at_level(logging.WARNING, logger="xmodal"):
        import_layout(tmp_path / "lab", layout)
    lines = [text for text in warnings(caplog) if said in text]
    print("\n".join(lines))
    assert len(lines) == count, lines
    named = "(train-prism_wood-000, train-prism_wood-001, train-prism_wood-002, and 1 more)"
    assert f"{tmp_path / 'lab' / where}: {line} {named}" in lines


def test_a_channel_constant_at_different_values_says_so(tmp_path, caplog):
    lines = import_yaws(tmp_path / "lab", [10.0, 20.0, 30.0, 40.0], [0, 0, 180], caplog, fys=(0.25, None, 0.3, 0.25))
    lines = [line for line in lines if "is constant" in line]
    print("\n".join(lines))
    assert lines == [
        f"{tmp_path / 'lab/recordings.yaml'}: channel ft_fy is constant at 2 values, 0.25 to 0.3, over 3 of 4 "
        "recordings (train-prism_wood-000, train-prism_wood-002, test-prism_wood-000)"
    ]


def test_a_constant_channel_says_what_the_models_see(tmp_path, caplog):
    from xmodal.ingest.scaling import fit_scalers

    rng = np.random.default_rng(0)
    pd.DataFrame({"time_s": np.arange(100) / 50, "ft_fx": rng.normal(size=100), "ee_y": 0.0}).to_parquet(
        tmp_path / "train.parquet"
    )
    with caplog.at_level(logging.WARNING, logger="xmodal"):
        fit_scalers([tmp_path / "train.parquet"], tmp_path / "scalers.json", 0.2, 0.8)
    print(caplog.messages)
    assert caplog.messages == [
        "channel ee_y is constant (0) over the training split: scaled, it reads the lower bound of the scaling "
        "range (normalise.low, 0.2) in every window, so the models get no information from it"
    ]


TABLES = "recordings labelled by a table (labels.csv, e.g. sequences/train/prism_wood/train-prism_wood-00"


@pytest.mark.parametrize(
    ("snapshots", "tables", "words"),
    [
        (False, 0, "has no snapshots folder"),
        (True, 1, f"has 1 of 2 {TABLES}1) instead of camera frames"),
        (False, 2, f"has no snapshots folder and has 2 of 2 {TABLES}0) instead of camera frames"),
    ],
    ids=["no-snapshots", "label-tables", "both"],
)
def test_the_workflow_says_why_a_dataset_has_no_phase_1(tmp_path, snapshots, tables, words):
    from xmodal.config import has_vision, no_vision_reason

    raw = tmp_path / "data/raw/lab"
    for k in range(2):
        recording = raw / f"sequences/train/prism_wood/train-prism_wood-{k:03d}"
        recording.mkdir(parents=True)
        (recording / ("labels.csv" if k >= 2 - tables else "frames.csv")).write_text("time_s\n")
    if snapshots:
        (raw / "snapshots/train/prism_wood").mkdir(parents=True)
    assert not has_vision("path", raw)
    assert no_vision_reason(raw) == f"{raw} {words}"
