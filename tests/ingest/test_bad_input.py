"""Every kind of bad input gets an InputError naming the file and the problem, with no partial output."""

import re

import numpy as np
import pandas as pd
import pytest
import yaml

from helpers.workflow import tree_digest
from xmodal.core.errors import InputError
from xmodal.datasets.windows import make_windows
from xmodal.ingest.scaling import fit_scalers
from xmodal.ingest.signals import ingest_shard
from xmodal.label.labelling import label_frames, label_snapshots
from xmodal.raw.format import sequence_shard, snapshot_shard
from xmodal.raw.metadata import read_metadata

OBJ = "prism_wood"


def recording(root):
    return next(sequence_shard(root, "train", OBJ).iterdir())


def ingest(root, out):
    meta_path = root / "dataset.yaml"
    return ingest_shard(sequence_shard(root, "train", OBJ), read_metadata(meta_path), out, 50)


def rewrite_signals(root, change):
    path = recording(root) / "signals.parquet"
    frame = pd.read_parquet(path)
    change(frame).to_parquet(path, index=False)
    return path


def expect_failure(root, tmp_path, match, action=None):
    """Run ingestion (or `action`), expect InputError matching `match`; no output, raw untouched."""
    out = tmp_path / "out.parquet"
    before = tree_digest(root)
    with pytest.raises(InputError, match=match) as info:
        (action or (lambda: ingest(root, out)))()
    assert not out.exists()
    assert tree_digest(root) == before
    return info.value


def test_clean_recording_ingests(raw_copy, tmp_path):
    table = ingest(raw_copy, tmp_path / "ok.parquet")
    assert len(table) == 300 and np.allclose(np.diff(table["time_s"]), 0.02)


def test_truncated_parquet(raw_copy, tmp_path):
    path = recording(raw_copy) / "signals.parquet"
    path.write_bytes(path.read_bytes()[:300])
    err = expect_failure(raw_copy, tmp_path, "not a readable Parquet")
    assert err.where == str(path)


def test_missing_channel(raw_copy, tmp_path):
    path = rewrite_signals(raw_copy, lambda f: f.drop(columns=["ft_fz"]))
    err = expect_failure(raw_copy, tmp_path, r"missing channel column\(s\) \['ft_fz'\]")
    assert err.where == str(path)


def test_nan(raw_copy, tmp_path):
    def poison(frame):
        frame.loc[42, "tactile_s2_u3"] = np.nan
        return frame

    rewrite_signals(raw_copy, poison)
    expect_failure(raw_copy, tmp_path, "NaN/inf.*tactile_s2_u3.*row 42")


def test_a_boolean_channel_is_refused_not_read_as_zero_and_one(raw_copy, tmp_path):
    """Issue 24: pandas counts booleans as numbers, so a flag column used to become 0/1 silently."""
    path = rewrite_signals(raw_copy, lambda f: f.assign(ft_fz=f["ft_fz"] > 0))
    assert expect_failure(raw_copy, tmp_path, "column 'ft_fz' holds booleans").where == str(path)


def test_an_int64_sentinel_is_refused_not_squashing_the_channel(raw_copy, tmp_path):
    """Issue 24: one INT64_MAX among integer samples flattened the scaled channel to 0.2, with only a warning."""

    def sentinel(frame):
        counts = (frame["mic_1"] * 1000).round().astype("int64")
        counts.iloc[7] = np.iinfo(np.int64).max
        return frame.assign(mic_1=counts)

    path = rewrite_signals(raw_copy, sentinel)
    assert expect_failure(raw_copy, tmp_path, r"'mic_1' holds 9223372036854775807 at row 7, beyond").where == str(path)


def test_a_folder_where_a_file_belongs_is_named_as_such(raw_copy, tmp_path):
    """Issue 24: a folder named signals.parquet was reported as a missing file."""
    path = recording(raw_copy) / "signals.parquet"
    path.unlink()
    path.mkdir()
    assert expect_failure(raw_copy, tmp_path, "is a folder where the recording's signals file belongs").where == str(
        path
    )


def test_non_monotonic_time(raw_copy, tmp_path):
    def swap(frame):
        frame.loc[10, "time_s"], frame.loc[11, "time_s"] = frame.loc[11, "time_s"], frame.loc[10, "time_s"]
        return frame

    rewrite_signals(raw_copy, swap)
    expect_failure(raw_copy, tmp_path, "not strictly increasing")


def test_wrong_rate(raw_copy, tmp_path):
    rewrite_signals(raw_copy, lambda f: f.assign(time_s=f["time_s"] / 2))  # really 100 Hz
    expect_failure(raw_copy, tmp_path, "sampling rate 100.00 Hz does not match the declared 50")


def test_gap_in_timestamps(raw_copy, tmp_path):
    rewrite_signals(raw_copy, lambda f: f.assign(time_s=f["time_s"] + (f.index >= 150) * 1.0))
    expect_failure(raw_copy, tmp_path, "gap of 1.020 s")


def test_other_declared_rate_is_resampled(raw_copy, tmp_path):
    meta = yaml.safe_load((raw_copy / "dataset.yaml").read_text())
    meta["rate_hz"] = 100
    (raw_copy / "dataset.yaml").write_text(yaml.safe_dump(meta))
    rewrite_signals(raw_copy, lambda f: f.assign(time_s=f["time_s"] / 2))
    table = ingest(raw_copy, tmp_path / "ok.parquet")
    assert len(table) == 150 and np.allclose(np.diff(table["time_s"]), 0.02)


def test_malformed_metadata(raw_copy, tmp_path):
    meta = yaml.safe_load((raw_copy / "dataset.yaml").read_text())
    del meta["rate_hz"]
    (raw_copy / "dataset.yaml").write_text(yaml.safe_dump(meta))
    expect_failure(raw_copy, tmp_path, "lacks the key 'rate_hz'", lambda: read_metadata(raw_copy / "dataset.yaml"))
    (raw_copy / "dataset.yaml").write_text("rate_hz: [unclosed")
    expect_failure(
        raw_copy, tmp_path, "cannot read the dataset metadata", lambda: read_metadata(raw_copy / "dataset.yaml")
    )


def test_metadata_channel_with_wrong_unit(raw_copy, tmp_path):
    meta = yaml.safe_load((raw_copy / "dataset.yaml").read_text())
    meta["channels"][6]["unit"] = "kgf"
    (raw_copy / "dataset.yaml").write_text(yaml.safe_dump(meta))
    expect_failure(raw_copy, tmp_path, "'ft_fx' has unit 'kgf'")


def test_missing_frame_file(raw_copy, tmp_path):
    frame = recording(raw_copy) / "frames/0007.png"
    frame.unlink()
    assert expect_failure(raw_copy, tmp_path, "does not exist").where == str(frame)


def label(root, out):
    return label_frames(
        sequence_shard(root, "train", OBJ),
        read_metadata(root / "dataset.yaml"),
        OBJ,
        {"hsv_lower": [100, 120, 40], "hsv_upper": [130, 255, 255], "min_area_px": 12},
        out,
    )


def test_unreadable_frame(raw_copy, tmp_path):
    frame = recording(raw_copy) / "frames/0003.png"
    frame.write_bytes(b"not a png at all")
    err = expect_failure(raw_copy, tmp_path, "not a readable image", lambda: label(raw_copy, tmp_path / "out.parquet"))
    assert err.where == str(frame)


def hide_the_object(frame) -> None:
    import cv2

    image = cv2.imread(str(frame))
    image[:] = (80, 150, 200)  # wood-coloured, no blue blob
    cv2.imwrite(str(frame), image)


def test_a_frame_without_the_object_is_left_out_and_named(raw_copy, tmp_path, caplog):
    frame = recording(raw_copy) / "frames/0005.png"
    hide_the_object(frame)
    with caplog.at_level("WARNING", logger="xmodal.label.labelling"):
        table = label(raw_copy, tmp_path / "out.parquet")
    assert "frames/0005.png" not in set(table["file"]) and len(table) == 59
    assert f"{frame}: no label (no object found)" in caplog.text


def test_a_recording_whose_frames_mostly_fail_is_an_error(raw_copy, tmp_path):
    frames = sorted((recording(raw_copy) / "frames").glob("*.png"))
    for frame in frames[:13]:  # 13 of 60: more than a fifth
        hide_the_object(frame)
    err = expect_failure(
        raw_copy,
        tmp_path,
        r"13 of 60 frame\(s\) cannot be labelled: .*\(no object found\)",
        lambda: label(raw_copy, tmp_path / "out.parquet"),
    )
    assert err.where == str(frames[0])


def test_snapshot_without_the_object(raw_copy, tmp_path):
    import cv2

    shard = snapshot_shard(raw_copy, "train", OBJ)
    victim = sorted(shard.glob("*.png"))[0]
    cv2.imwrite(str(victim), np.full((96, 96, 3), 200, np.uint8))
    params = {"hsv_lower": [100, 120, 40], "hsv_upper": [130, 255, 255], "min_area_px": 12}
    expect_failure(
        raw_copy,
        tmp_path,
        "no object found",
        lambda: label_snapshots(shard, read_metadata(raw_copy / "dataset.yaml"), OBJ, params, tmp_path / "out.parquet"),
    )


def test_sequence_shorter_than_a_window(raw_copy, tmp_path):
    signals = ingest(raw_copy, tmp_path / "signals" / f"{OBJ}.parquet")
    labels = label(raw_copy, tmp_path / "labels" / f"{OBJ}.parquet")
    scalers = fit_scalers([tmp_path / "signals" / f"{OBJ}.parquet"], tmp_path / "scalers.json", 0.2, 0.8)
    out = tmp_path / "windows.npz"
    with pytest.raises(InputError, match=r"300 steps .* shorter than one window \(400 steps\)") as info:
        make_windows(
            [tmp_path / "signals" / f"{OBJ}.parquet"],
            [tmp_path / "labels" / f"{OBJ}.parquet"],
            scalers,
            400,
            50,
            0.1,
            out,
        )
    assert info.value.where == signals["source"].iloc[0]
    assert not out.exists()
    assert len(labels) == 60


def rewrite_frames_index(root, change):
    path = recording(root) / "frames.csv"
    change(pd.read_csv(path)).to_csv(path, index=False)
    return path


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda f: f.assign(time_s=f["time_s"].astype(str) + "s"), "column 'time_s' is not numeric"),
        (lambda f: f.assign(time_s=f["time_s"].where(f.index != 4, float("nan"))), "NaN or infinite"),
        (lambda f: f.assign(file=f["file"].where(f.index != 2, "../../../../dataset.yaml")), "would lie outside"),
        (lambda f: f.assign(file=f["file"].where(f.index != 2, "/etc/hostname")), "must be a path relative"),
    ],
)
def test_a_bad_frames_table_names_the_file(raw_copy, tmp_path, change, message):
    index = rewrite_frames_index(raw_copy, change)
    assert expect_failure(raw_copy, tmp_path, message).where == str(index)


@pytest.mark.parametrize("kind", ["link loop", "dangling link", "stray file"])
def test_an_unreadable_recording_is_never_skipped(raw_copy, tmp_path, kind):
    shard = sequence_shard(raw_copy, "train", OBJ)
    entry = shard / "train-extra-001"
    if kind == "link loop":
        entry.symlink_to(entry)
    elif kind == "dangling link":
        entry.symlink_to(shard / "nowhere")
    else:
        entry.write_text("not a folder")
    assert expect_failure(raw_copy, tmp_path, "recording folder").where == str(entry)


def test_a_recording_fewer_than_the_twin_recorded_is_an_error(raw_copy, tmp_path):
    shard = sequence_shard(raw_copy, "train", OBJ)
    action = lambda: ingest_shard(shard, read_metadata(raw_copy / "dataset.yaml"), tmp_path / "out.parquet", 50, 2)  # noqa: E731
    assert expect_failure(
        raw_copy, tmp_path, "holds 1 recording\\(s\\), the configuration records 2", action
    ).where == str(shard)


@pytest.mark.parametrize(
    "hidden, words",
    [
        (range(0, 2), "frames/0000.png to frames/0001.png (2 in a row)"),
        (range(20, 24), "frames/0020.png to frames/0023.png (4 in a row)"),
    ],
)
def test_a_run_of_unlabelled_frames_is_an_error(raw_copy, tmp_path, hidden, words):
    """Few enough in all, but in a row: at the start windows would reach past the labels, inside they would
    interpolate across a long blind stretch."""
    frames = sorted((recording(raw_copy) / "frames").glob("*.png"))
    for k in hidden:
        hide_the_object(frames[k])
    err = expect_failure(raw_copy, tmp_path, re.escape(words), lambda: label(raw_copy, tmp_path / "out.parquet"))
    assert err.where == str(recording(raw_copy))


def replace_frames_by_table(rec, rows: str) -> None:
    import shutil

    (rec / "frames.csv").unlink()
    shutil.rmtree(rec / "frames")
    (rec / "labels.csv").write_text("time_s,x_mm,y_mm,theta_deg\n" + rows)


def test_a_label_table_labels_its_recording(raw_copy, tmp_path):
    """A recording without frames is labelled by its table; the shape is the object's, theta mod 180."""
    rec = recording(raw_copy)
    replace_frames_by_table(rec, "0.0,4.0,-2.0,30.0\n6.0,8.0,-2.0,200.0\n")
    ingest(raw_copy, tmp_path / "ok.parquet")
    labels = label(raw_copy, tmp_path / "labels.parquet")
    rows = labels[labels["recording"] == rec.name]
    assert list(rows["x_mm"]) == [4.0, 8.0] and list(rows["theta_deg"]) == pytest.approx([30.0, 20.0])
    assert (rows["shape_label"] == read_metadata(raw_copy / "dataset.yaml").object(OBJ).shape_label).all()


@pytest.mark.parametrize(
    "rows, message",
    [
        ("0.0,4.0,-2.0,30.0\n", "1 row"),
        ("0.0,4.0,-2.0,30.0\n0.0,4.0,-2.0,30.0\n", "not strictly increasing"),
        ("0.0,4.0,-2.0,30.0\n1.0,,-2.0,30.0\n", "'x_mm' holds an empty"),
        ("0.0,4.0,-2.0,30.0\n1.0,4.0,-2.0,\n", "'theta_deg' holds an empty"),  # a prism has an orientation
        ("0.0,4.0,-2.0,30.0\n1.0,four,-2.0,30.0\n", "'x_mm' is not numeric"),
        # issue 24: label tables get the plausibility a camera's labels have by construction
        ("0.0,4.0,-2.0,30.0\n1.0,60.0,-2.0,30.0\n", r"row 1 .*\(60, -2\) mm, outside the box's inner floor"),
        ("0.0,4.0,-2.0,30.0\n0.001,40.0,-2.0,30.0\n", "moves 36000 mm/s between rows 0 and 1"),
    ],
    ids=["one_row", "time_repeats", "no_position", "no_orientation", "text", "outside_box", "too_fast"],
)
def test_a_bad_label_table_names_the_file(raw_copy, tmp_path, rows, message):
    rec = recording(raw_copy)
    replace_frames_by_table(rec, rows)
    assert expect_failure(raw_copy, tmp_path, message).where == str(rec / "labels.csv")


def test_a_recording_with_both_or_neither_label_source_is_an_error(raw_copy, tmp_path):
    rec = recording(raw_copy)
    (rec / "labels.csv").write_text("time_s,x_mm,y_mm,theta_deg\n0,1,2,3\n9,1,2,3\n")
    assert expect_failure(raw_copy, tmp_path, "holds both frames.csv").where == str(rec)
    (rec / "labels.csv").unlink()
    (rec / "frames.csv").unlink()
    expect_failure(raw_copy, tmp_path, "holds neither frames.csv")
