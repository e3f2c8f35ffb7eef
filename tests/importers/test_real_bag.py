"""Bags recorded on real robots (tests/fixtures/real_bags) through the importer: a KUKA LWR's joint
states also through the whole DAG (no camera, no sensor of the twin, labels from tables), and a
PR2's /tf and joint states for the quirks of real drivers.

The arm's measured joint torques and joint angles become 14 channels of the lab's own, picked from
the JointState by joint name and as an array; the 41 s bag is cut into seven recordings by span.
No object was in a box when it was recorded, so the labels are made up: the test checks the flow
(import, windows, training of the baseline and the references, evaluation), not what is learnt.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pandas as pd
import pytest
import yaml
from rosbags.highlevel import AnyReader

from helpers.real_bag import BAG, SHA256, SPAN_S, SPLITS, write_inputs
from helpers.workflow import REPO, copy_workflow, snakemake, tree_digest
from xmodal.evaluate.models import CONSTANT
from xmodal.raw.format import sequence_shard
from xmodal.raw.metadata import read_metadata


def test_the_fixture_is_the_published_bag():
    assert hashlib.sha256(BAG.read_bytes()).hexdigest() == SHA256


def test_a_real_arms_joint_states_import_as_own_channels(tmp_path, caplog):
    import logging

    from xmodal.importers import import_rosbag

    mapping_path, recordings, _ = write_inputs(tmp_path)
    with caplog.at_level(logging.WARNING, logger="xmodal.importers"):
        import_rosbag(mapping_path, recordings, tmp_path / "raw")
    assert "is used in the" not in caplog.text  # one log in three splits, but disjoint spans of it: no warning
    meta = read_metadata(tmp_path / "raw/dataset.yaml")
    assert meta.camera is None and len(meta.channel_names) == 14
    assert {group for _, group in meta.channel_groups} == {"joint_position", "joint_torque"}
    rec = sequence_shard(tmp_path / "raw", "train", "prism_wood") / "train-prism_wood-000"
    signals = pd.read_parquet(rec / "signals.parquet")
    assert signals["time_s"].iloc[-1] == pytest.approx(SPAN_S, abs=0.03)
    # the imported values are the bag's, interpolated at 50 Hz from its 100 Hz header stamps
    with AnyReader([BAG]) as reader:
        messages = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()]
        start_ns = reader.start_time
    stamps = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec - start_ns for m in messages]) / 1e9
    bag = np.array([(0.0, *m.position, *m.effort) for m in messages])
    first = stamps[stamps >= 5.0][0]  # the span starts at its first message
    for j in range(7):
        assert np.allclose(signals[f"q_{j}"], np.interp(first + signals["time_s"], stamps, bag[:, 1 + j]), atol=1e-9)
        assert np.allclose(signals[f"tau_{j}"], np.interp(first + signals["time_s"], stamps, bag[:, 8 + j]))
    assert signals["tau_1"].std() > 1.0  # the arm moves: a real, varying torque (N m)
    labels = pd.read_csv(
        sequence_shard(tmp_path / "raw", "train", "sphere_small") / "train-sphere_small-000/labels.csv"
    )
    assert labels["time_s"].iloc[0] < 0 < labels["time_s"].iloc[-1]  # moved onto the recording's clock


@pytest.mark.slow
def test_a_real_bag_without_camera_runs_the_whole_dag(tmp_path):
    from xmodal.cli import main

    mapping_path, recordings, _ = write_inputs(tmp_path)
    out = tmp_path / "raw"
    args = ["import-rosbag", "--mapping", str(mapping_path), "--recordings", str(recordings), "--out", str(out)]
    assert main(args) == 0
    workdir = copy_workflow(tmp_path / "wf")
    lab = tmp_path / "lab.yaml"
    data = {"source": "path", "path": str(out), "objects": [obj for _, obj in SPLITS[-3:]]}
    lab.write_text(yaml.safe_dump({"dataset": "kuka", "data": data}))
    before, bag_before = tree_digest(out), hashlib.sha256(BAG.read_bytes()).hexdigest()
    result = snakemake(workdir, "--cores", "2", "all", "--configfile", "config/quick.yaml", str(lab))
    assert result.returncode == 0, result.stderr[-4000:]
    assert "phase 1 and the runs" in result.stderr
    assert tree_digest(out) == before and hashlib.sha256(BAG.read_bytes()).hexdigest() == bag_before == SHA256
    windows = np.load(workdir / "data/processed/kuka/windows/L100_S50/train.npz", allow_pickle=False)
    assert windows["X"].shape[1:] == (100, 14) and list(windows["channels"])[:2] == ["q_0", "q_1"]
    overall = pd.read_csv(workdir / "results/kuka/reproduction/evaluation/overall.csv")
    assert set(overall["model"]) == {"baseline (none)", "GRU reference (none)", "ExtraTrees reference", CONSTANT}
    assert overall[["position_error_mm"]].notna().all().all()


def edit_first_table(recordings, edit) -> None:
    """Rewrite the first recording's label table (a sphere's, see SPLITS) through `edit(table)`."""
    spec = yaml.safe_load(recordings.read_text())
    entry = next(e for e in spec["sequences"] if "labels" in e)
    path = recordings.parent / entry["labels"]
    edit(pd.read_csv(path)).to_csv(path, index=False)


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (lambda t: t.assign(time_s=t["time_s"] - t["time_s"].iloc[0]), "look like seconds from the log's start"),
        (lambda t: t[t["time_s"] < t["time_s"].iloc[0] + 10.0], "a table must cover its recording; extend the table"),
    ],
    ids=["seconds-from-start", "partial"],
)
def test_a_label_table_that_misses_its_recording_names_the_table(tmp_path, edit, words):
    from xmodal.core.errors import InputError
    from xmodal.importers import import_rosbag

    mapping_path, recordings, _ = write_inputs(tmp_path)
    edit_first_table(recordings, edit)
    with pytest.raises(InputError) as err:
        import_rosbag(mapping_path, recordings, tmp_path / "raw")
    assert err.value.where == str(tmp_path / "labels_1.csv") and words in err.value.problem, err.value
    assert "recording train-sphere_small-000 runs" in err.value.problem and not (tmp_path / "raw").exists()


def test_a_spheres_table_may_leave_out_theta_and_a_span_past_the_end_is_warned(tmp_path, caplog):
    import logging

    from xmodal.importers import import_rosbag

    mapping_path, recordings, _ = write_inputs(tmp_path)
    edit_first_table(recordings, lambda t: t.drop(columns="theta_deg"))
    spec = yaml.safe_load(recordings.read_text())
    spec["sequences"][-1]["span_s"] = [33.0, 50.0]
    recordings.write_text(yaml.safe_dump(spec))
    with caplog.at_level(logging.WARNING, logger="xmodal.importers"):
        import_rosbag(mapping_path, recordings, tmp_path / "raw")
    assert "span_s [33.0, 50.0] ends after the log, which ends at 41.0" in caplog.text
    labels = pd.read_csv(
        sequence_shard(tmp_path / "raw", "train", "sphere_small") / "train-sphere_small-000/labels.csv"
    )
    assert labels["theta_deg"].isna().all() and len(labels) > 2


PR2_BAG = BAG.with_name("pr2_tf_joint_states.bag")
PR2_SHA256 = "f73062d546339e609b455931c2f3c4afec5b5906c3b1aaa1786be9dc74796634"
PAIR = "transforms[odom_combined>base_footprint]"  # robot_pose_ekf's, one of eleven /tf publishers


def test_a_real_pr2s_tf_and_joint_states_import_by_frame_pair_and_joint_name(tmp_path):
    """The old tf/tfMessage type, frames with a leading slash, publishers whose messages lack the pair
    (skipped), the pair's own stamp as the time, and joints picked by name from 45."""
    from xmodal.importers import import_rosbag

    assert hashlib.sha256(PR2_BAG.read_bytes()).hexdigest() == PR2_SHA256
    mapping = {
        "rate_hz": 50,
        "frame_rate_hz": 10,
        "box": {"inner_mm": [87.4, 107.4, 57.4]},
        "own_channels": {
            "base_x": {"unit": "mm", "group": "base"},
            "torso_effort": {"unit": "N", "group": "joint_effort"},
            "laser_tilt": {"unit": "rad", "group": "joint_position"},
        },
        "topics": {
            "/tf": {
                "type": "tf/tfMessage",
                "stamp": {"field": f"{PAIR}.header.stamp"},
                "fields": {"base_x": {"field": f"{PAIR}.transform.translation.x", "scale": 1000}},
            },
            "/joint_states": {
                "type": "sensor_msgs/JointState",
                "fields": {
                    "torso_effort": "effort[torso_lift_joint]",
                    "laser_tilt": "position[laser_tilt_mount_joint]",
                },
            },
        },
    }
    (tmp_path / "mapping.yaml").write_text(yaml.safe_dump(mapping))
    entry = {
        "split": "train",
        "object": "prism_wood",
        "path": str(PR2_BAG),
        "pose": {"x_mm": 1, "y_mm": 2, "theta_deg": 3},
    }
    recordings = {"name": "pr2", "objects_file": str(REPO / "config/objects.yaml"), "sequences": [entry]}
    (tmp_path / "recordings.yaml").write_text(yaml.safe_dump(recordings))
    import_rosbag(tmp_path / "mapping.yaml", tmp_path / "recordings.yaml", tmp_path / "raw")
    signals = pd.read_parquet(
        sequence_shard(tmp_path / "raw", "train", "prism_wood") / "train-prism_wood-000/signals.parquet"
    )
    # the expected values, read from the bag directly
    pose, tilt = [], []
    with AnyReader([PR2_BAG]) as reader:
        for connection, _, raw in reader.messages():
            msg = reader.deserialize(raw, connection.msgtype)
            if connection.topic == "/tf":
                pose += [
                    (t.header.stamp.sec * 10**9 + t.header.stamp.nanosec, t.transform.translation.x)
                    for t in msg.transforms
                    if (t.header.frame_id, t.child_frame_id) == ("/odom_combined", "/base_footprint")
                ]
            elif connection.topic == "/joint_states":
                stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
                tilt.append((stamp, msg.position[list(msg.name).index("laser_tilt_mount_joint")]))
    pose, tilt = np.array(pose, dtype=float), np.array(tilt, dtype=float)
    start = max(pose[0, 0], tilt[0, 0])  # the recording starts where both sources have begun
    t = start + signals["time_s"].to_numpy() * 1e9
    assert len(pose) > 100 and np.allclose(signals["base_x"], 1000 * np.interp(t, pose[:, 0], pose[:, 1]), atol=1e-6)
    assert np.allclose(signals["laser_tilt"], np.interp(t, tilt[:, 0], tilt[:, 1]), atol=1e-6)
    assert np.ptp(signals["laser_tilt"]) > 1.0  # the tilting laser sweeps: a real, moving joint
