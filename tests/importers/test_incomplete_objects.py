"""The import names a training object the workflow will refuse: no test recording, or fewer than two
training recordings (docs/import.md states the rule)."""

from __future__ import annotations

import logging

import pytest
import yaml

from helpers.lab_layouts import OBJECTS_FILE, POSES, two_fixed_poses
from xmodal.cli import main


def import_entries(root, splits):
    log, mapping, entries, _, _ = two_fixed_poses(root)
    (root / "mapping.yaml").write_text(yaml.safe_dump(mapping))
    sequences = [
        {**entry, "split": split, "object": "prism_wood", "path": log.name, "pose": pose}
        for split, pose, entry in zip(splits, POSES, entries)
    ]
    recordings = {"name": "lab", "objects_file": str(OBJECTS_FILE), "sequences": sequences}
    (root / "recordings.yaml").write_text(yaml.safe_dump(recordings))
    args = ["import-csv", "--mapping", str(root / "mapping.yaml"), "--recordings", str(root / "recordings.yaml")]
    return main([*args, "--out", str(root / "raw")])


@pytest.mark.parametrize(
    "splits, counts",
    [(("train", "train", "train"), "3 training and 0 test"), (("train", "test", "test"), "1 training and 2 test")],
)
def test_an_object_the_workflow_cannot_use_is_named_at_import(tmp_path, caplog, splits, counts):
    with caplog.at_level(logging.WARNING, logger="xmodal"):
        assert import_entries(tmp_path, splits) == 0
    said = [r.getMessage() for r in caplog.records if "the workflow needs" in r.getMessage()]
    assert len(said) == 1 and f"object prism_wood has {counts} recording(s)" in said[0]
    assert "data.objects" in said[0] and "docs/import.md" in said[0]


def test_a_complete_object_is_not_named(tmp_path, caplog):
    with caplog.at_level(logging.WARNING, logger="xmodal"):
        assert import_entries(tmp_path, ("train", "train", "test")) == 0
    assert not [r for r in caplog.records if "the workflow needs" in r.getMessage()]
