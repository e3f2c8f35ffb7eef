"""A recorded dataset that leaves phase 2 nothing to learn once validation sequences are held out is
refused before any job, for every model alike (datasets.learnability); the hold-out is the models' own."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml

from helpers.lab_layouts import import_layout
from helpers.workflow import copy_workflow, snakemake, tree_digest
from xmodal.core.errors import InputError
from xmodal.datasets.learnability import HoldOut, check_something_to_learn
from xmodal.datasets.splits import held_out_recordings, validation_sequences
from xmodal.raw.format import LABEL_TABLE, sequence_shard
from xmodal.raw.metadata import read_metadata

SEEDS = HoldOut(experiment="reproduction", seeds=tuple(range(10)), per_object=1, train_sequences=None)


@pytest.fixture(scope="module")
def still_log(tmp_path_factory):
    """One object in two fixed-pose training recordings and one test recording, imported as a lab would."""
    raw, _, _ = import_layout(tmp_path_factory.mktemp("still") / "lab", "two_fixed_poses")
    return raw


def copy_raw(raw, dest):
    shutil.copytree(raw, dest)
    return dest


def test_two_fixed_poses_leave_nothing_to_learn_and_the_message_says_why(still_log):
    meta = read_metadata(still_log / "dataset.yaml")
    with pytest.raises(InputError) as err:
        check_something_to_learn(still_log, meta, ["prism_wood"], [SEEDS])
    message = str(err.value)
    assert str(still_log / "sequences" / "train") in message
    assert "val_sequences_per_object" in message and "seed 0 of experiment 'reproduction'" in message
    assert "one pose of one shape" in message and "prism_wood: 2" in message
    left = {"train-prism_wood-000", "train-prism_wood-001"} - held_out_recordings(
        {"prism_wood": ["train-prism_wood-000", "train-prism_wood-001"]}, 1, 0
    )["prism_wood"]
    assert f"prism_wood/{left.pop()}" in message  # the recording the models would train on


def shift_pose(table_path, row: int, dx_mm: float):
    """Move the object's x in one row of a label table (a fixed pose is two equal rows)."""
    lines = table_path.read_text().splitlines()
    cells = lines[1 + row].split(",")
    cells[1] = str(float(cells[1]) + dx_mm)
    lines[1 + row] = ",".join(cells)
    table_path.write_text("\n".join(lines) + "\n")


def test_a_third_pose_leaves_two_after_the_hold_out(still_log, tmp_path):
    raw = copy_raw(still_log, tmp_path / "raw")
    shard = sequence_shard(raw, "train", "prism_wood")
    shutil.copytree(shard / "train-prism_wood-000", shard / "train-prism_wood-002")
    shift_pose(shard / "train-prism_wood-002" / LABEL_TABLE, 0, 7.0)
    shift_pose(shard / "train-prism_wood-002" / LABEL_TABLE, 1, 7.0)
    check_something_to_learn(raw, read_metadata(raw / "dataset.yaml"), ["prism_wood"], [SEEDS])


def test_an_object_moving_in_every_recording_leaves_something(still_log, tmp_path):
    raw = copy_raw(still_log, tmp_path / "raw")
    shard = sequence_shard(raw, "train", "prism_wood")
    for rec in ("train-prism_wood-000", "train-prism_wood-001"):
        shift_pose(shard / rec / LABEL_TABLE, 1, 5.0)  # it slides 5 mm over the recording
    check_something_to_learn(raw, read_metadata(raw / "dataset.yaml"), ["prism_wood"], [SEEDS])


def test_one_moving_recording_is_not_enough_when_the_still_one_may_be_left(still_log, tmp_path):
    raw = copy_raw(still_log, tmp_path / "raw")
    shard = sequence_shard(raw, "train", "prism_wood")
    shift_pose(shard / "train-prism_wood-001" / LABEL_TABLE, 1, 5.0)
    seeds = [
        s
        for s in range(10)
        if "train-prism_wood-001"
        in held_out_recordings({"prism_wood": ["train-prism_wood-000", "train-prism_wood-001"]}, 1, s)["prism_wood"]
    ]
    assert seeds  # some seed holds the moving recording out and trains on the still one
    with pytest.raises(InputError, match=f"seed {seeds[0]} of experiment"):
        check_something_to_learn(raw, read_metadata(raw / "dataset.yaml"), ["prism_wood"], [SEEDS])


def test_the_check_reads_only_label_tables(still_log, tmp_path):
    """A recording labelled from camera frames moves under the camera: not judged before labelling."""
    raw = copy_raw(still_log, tmp_path / "raw")
    rec = sequence_shard(raw, "train", "prism_wood") / "train-prism_wood-000"
    (rec / LABEL_TABLE).unlink()
    (rec / "frames.csv").write_text("file,time_s\n")
    check_something_to_learn(raw, read_metadata(raw / "dataset.yaml"), ["prism_wood"], [SEEDS])


def test_the_workflow_refuses_it_before_any_job_for_every_model(still_log, tmp_path):
    workdir = copy_workflow(tmp_path / "wf")
    before = tree_digest(still_log)
    lab = tmp_path / "lab.yaml"
    config = {"dataset": "still", "data": {"source": "path", "path": str(still_log), "objects": ["prism_wood"]}}
    lab.write_text(yaml.safe_dump(config))
    result = snakemake(workdir, "-n", "--configfile", "config/quick.yaml", str(lab), timeout=300)
    said = result.stdout + result.stderr  # Snakemake prints a workflow error on stdout
    assert result.returncode != 0
    assert "invalid data source" in said and "nothing to learn" in said, said[-2000:]
    assert "experiment 'reproduction'" in said and "Traceback" not in said
    assert not (workdir / "results").exists() or not any((workdir / "results").iterdir())
    assert tree_digest(still_log) == before  # the raw folder is only read


def test_the_models_hold_out_what_the_check_holds_out():
    recordings = np.array(["r2", "r0", "r1", "r0", "q5", "q1", "q1"])
    objects = np.array(["a", "a", "a", "a", "b", "b", "b"])
    for seed in range(5):
        held = held_out_recordings({"a": ["r0", "r1", "r2"], "b": ["q1", "q5"]}, 1, seed)
        mask = validation_sequences(recordings, objects, 1, seed)
        expected = [rec in held[obj] for rec, obj in zip(recordings, objects)]
        assert mask.tolist() == expected
