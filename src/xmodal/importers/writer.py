"""Writing an imported dataset: the raw-format folder, replaced atomically as a whole."""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterator
from contextvars import ContextVar
from pathlib import Path

import pandas as pd

from xmodal.core.errors import InputError
from xmodal.core.names import inside
from xmodal.importers.mapping import Rig
from xmodal.importers.recordings import Recordings, SequenceEntry, SnapshotEntry
from xmodal.importers.series import ImportNotes, Series, cut_log, resample
from xmodal.raw.format import (
    FRAME_INDEX,
    LABEL_TABLE,
    atomic_directory,
    dataset_metadata,
    read_image,
    sequence_shard,
    snapshot_shard,
    write_image,
    write_metadata,
    write_sequence,
)
from xmodal.raw.metadata import read_metadata

log = logging.getLogger("xmodal.importers")
# the notes of the import under way: write_recording adds each recording's, write_dataset warns once for
# all of them; a context variable, since the importers call write_recording with the entry alone
IMPORT_NOTES: ContextVar[ImportNotes | None] = ContextVar("import_notes", default=None)


def check_output(out: Path, inputs: list[Path]) -> None:
    """The import replaces `out` as a whole: refuse a folder that is not a dataset, or one holding inputs."""
    out = out.resolve()
    for item in map(Path.resolve, inputs):
        if item == out or out in item.parents:
            raise InputError(out, f"the output folder holds the input {item}; the import would delete it")
        if item.is_dir() and item in out.parents:
            raise InputError(out, f"the output folder lies inside the input {item}; inputs are never written to")
    if out.exists() and (not out.is_dir() or (any(out.iterdir()) and not (out / "dataset.yaml").is_file())):
        raise InputError(out, "exists and is not a raw dataset (no dataset.yaml); refusing to replace it")


def metadata(recordings: Recordings, rig: Rig, source: str) -> dict:
    if rig.camera is not None:  # the labeller back-projects each object's outline from its size
        unsized = [r["id"] for r in recordings.used_objects() if r["geometry"] is None or r["size_mm"] is None]
        if unsized:
            raise InputError(
                recordings.objects_file, f"objects {unsized} need geometry and size_mm: the mapping describes a camera"
            )
    return dataset_metadata(
        recordings.name,
        source,
        rig.rate_hz,
        rig.frame_rate_hz,
        recordings.used_objects(),
        dict(recordings.objects.shape_classes),
        rig.box["inner_mm"],
        rig.camera,
        list(rig.channels),
    )


def check_labels(mapping_path: Path, rig: Rig, recordings: Recordings) -> None:
    """Without a camera, every recording brings a label table and there are no snapshots to label."""
    if rig.camera is not None:
        return
    unlabelled = [e.name for e in recordings.sequences if not e.labelled_by_table]
    if unlabelled:
        raise InputError(
            recordings.path,
            f"recordings {unlabelled} have no labels, and the mapping {mapping_path} has no camera: "
            "give each labels: (a table over time) or pose: (fixed)",
        )
    if recordings.snapshots:
        raise InputError(recordings.path, f"snapshots need the camera block, which the mapping {mapping_path} lacks")


def copy_snapshots(root: Path, entry: SnapshotEntry, rig: Rig) -> None:
    """Re-encode each still as PNG (the labeller reads *.png), after checking it matches the camera."""
    shard = snapshot_shard(root, entry.split, entry.object)
    shard.mkdir(parents=True, exist_ok=True)
    want = (int(rig.camera["height_px"]), int(rig.camera["width_px"]), 3)
    for image_path in entry.images:
        rgb = read_image(image_path)
        if rgb.shape != want:
            raise InputError(
                image_path, f"snapshot is {rgb.shape[1]}x{rgb.shape[0]} px, the camera block says {want[1]}x{want[0]}"
            )
        write_image(shard / f"{image_path.stem}.png", rgb)


def write_recording(
    entry: SequenceEntry,
    directory: Path,
    log_series: list[Series],
    rig: Rig,
    where: Path,
    origin_s: float,
    frames: Callable[[float, float], Iterator],
) -> None:
    """One recording from its log's signals: the entry's part of the log on the rig's grid, written with
    its label table or with the camera frames that `frames(start, end)` yields for that span (seconds
    on the series' clock). origin_s: where the series' zero lies on the log's own clock, on which
    label tables count."""
    series = cut_log(log_series, entry.span_s, entry.trial, rig, where)
    start, end, signals = resample(series, rig, where)
    alone = IMPORT_NOTES.get() is None  # a recording written outside write_dataset warns about itself
    notes = ImportNotes() if alone else IMPORT_NOTES.get()
    notes.observe(entry.name, series, signals, rig)
    if alone:
        log_notes(notes, where, where)
    if entry.labelled_by_table:
        labels = entry.label_table(origin_s + start, float(signals["time_s"].iloc[-1]), rig.rate_hz)
        write_sequence(directory, signals, [], None, labels)
    else:
        write_sequence(directory, signals, frames(start, end), None)


def write_dataset(
    out: Path | str,
    mapping_path: Path,
    rig: Rig,
    recordings: Recordings,
    source: str,
    import_sequence: Callable[[SequenceEntry, Path], None],
) -> dict:
    """Write the whole raw dataset to `out` atomically; `import_sequence(entry, folder)` writes one
    recording folder (rawformat.write_sequence). Returns counts for the caller to report."""
    out = Path(out)
    check_output(out, [mapping_path, *recordings.inputs()])
    check_labels(mapping_path, rig, recordings)
    notes = ImportNotes()
    token = IMPORT_NOTES.set(notes)
    try:
        with atomic_directory(out) as scratch:
            write_all(scratch, rig, recordings, import_sequence)
            log_notes(notes, recordings.path, mapping_path)
            write_metadata(scratch / "dataset.yaml", metadata(recordings, rig, source))
            read_metadata(scratch / "dataset.yaml")
    finally:
        IMPORT_NOTES.reset(token)
    return {
        "out": str(out),
        "sequences": len(recordings.sequences),
        "snapshots": sum(len(s.images) for s in recordings.snapshots),
    }


def log_notes(notes: ImportNotes, recordings_path: Path, mapping_path: Path) -> None:
    """One line per source or channel for the whole import: slow sources (interpolated up) and angles split
    across ±180° under the mapping, where their fix goes, constant channels under the recordings file."""
    for line in notes.slow_lines():
        log.warning("%s: %s", mapping_path, line)
    for line in notes.constant_lines():
        log.warning("%s: %s", recordings_path, line)
    for line in notes.angle_lines():
        log.warning("%s: %s", mapping_path, line)


def write_all(
    scratch: Path, rig: Rig, recordings: Recordings, import_sequence: Callable[[SequenceEntry, Path], None]
) -> None:
    """Every recording and snapshot into the scratch folder."""
    for entry in recordings.sequences:
        directory = inside(scratch, sequence_shard(scratch, entry.split, entry.object) / entry.name, recordings.path)
        try:
            import_sequence(entry, directory)
        except InputError as err:  # one log may hold several recordings: say which entry failed
            raise InputError(err.where, f"{err.problem} (recording {entry.split}/{entry.name})") from err
        labels = LABEL_TABLE if entry.labelled_by_table else FRAME_INDEX
        rows = len(pd.read_csv(directory / labels))
        log.info("%s -> %s/%s/%s: %d rows of %s", entry.path, entry.split, entry.object, entry.name, rows, labels)
    for snapshots in recordings.snapshots:
        copy_snapshots(scratch, snapshots, rig)
