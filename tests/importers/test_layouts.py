"""Six layouts of real lab logs (tests/helpers/lab_layouts.py), imported camera-free with a mapping
written from docs/import.md alone, their values checked against the logs' own, and taken through the
data stages (ingestion, label tables, scalers, windows)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import yaml

from helpers.lab_layouts import LABELLING, LAYOUTS, OBJECTS_FILE, POSES, import_layout, vicon_custom
from xmodal.raw.format import sequence_shard
from xmodal.raw.metadata import read_metadata


@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_a_labs_log_imports_camera_free_from_the_docs_and_reaches_the_windows(tmp_path, name):
    from xmodal.datasets.windows import make_windows
    from xmodal.ingest.scaling import fit_scalers
    from xmodal.ingest.signals import ingest_shard
    from xmodal.label.labelling import label_frames

    raw, checks, first_s = import_layout(tmp_path / "lab", name)
    meta = read_metadata(raw / "dataset.yaml")
    assert meta.camera is None and meta.frame_rate_hz is None
    shard = sequence_shard(raw, "train", "prism_wood")
    recordings = sorted(p for p in shard.iterdir() if p.is_dir())
    count = len(recordings)
    assert count == 3 and len(list(sequence_shard(raw, "test", "prism_wood").iterdir())) == 1
    signals = pd.read_parquet(recordings[0] / "signals.parquet")
    t = first_s + signals["time_s"].to_numpy()
    for channel, expected in checks.items():  # the log's own values, on the recording's clock
        assert np.allclose(signals[channel], expected(t), atol=1e-3), (channel, signals[channel].head())
    centre = 180.0 if name == "vicon_custom" else 0.0  # the feed's centre_deg yaw
    for rec in recordings:  # each recording's yaw is brought within half a turn of it on its own
        yaw = pd.read_parquet(rec / "signals.parquet").get("ee_yaw")
        assert yaw is None or abs(np.median(yaw) - centre) <= 180.0
    work = tmp_path / "work"
    ingest_shard(shard, meta, work / "signals.parquet", 50)
    label_frames(shard, meta, "prism_wood", LABELLING, work / "labels.parquet")
    scalers = fit_scalers([work / "signals.parquet"], work / "scalers.json", 0.2, 0.8)
    windows = make_windows(
        [work / "signals.parquet"], [work / "labels.parquet"], scalers, 50, 25, meta.label_period_s, work / "w.npz"
    )
    assert windows["X"].shape[1:] == (50, len(meta.channel_names)) and len(set(windows["recording"])) == count
    assert np.isfinite(windows["X"]).all()
    for rec in set(windows["recording"]):  # each recording's pose, fixed over it
        assert np.ptp(windows["y"][windows["recording"] == rec], axis=0).max() == 0


def test_the_vicon_bag_really_lacks_its_definition(tmp_path):
    """The layout above passes only through the mapping's message_definitions."""
    from xmodal.core.errors import InputError
    from xmodal.importers import import_rosbag

    log, mapping, entries, _, _ = vicon_custom(tmp_path)
    mapping.pop("message_definitions")
    (tmp_path / "mapping.yaml").write_text(yaml.safe_dump(mapping))
    sequences = [{"split": "train", "object": "prism_wood", "path": log.name, "pose": POSES[0], **e} for e in entries]
    (tmp_path / "recordings.yaml").write_text(
        yaml.safe_dump({"name": "vicon", "objects_file": str(OBJECTS_FILE), "sequences": sequences})
    )
    with pytest.raises(InputError, match=r"vicon_msgs/msg/Position is unknown .*message_definitions in mapping.yaml"):
        import_rosbag(tmp_path / "mapping.yaml", tmp_path / "recordings.yaml", tmp_path / "raw")
