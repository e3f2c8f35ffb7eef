"""The recordings file: which log holds which object, split and recording name."""

from __future__ import annotations

import glob
import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from xmodal.core.errors import InputError
from xmodal.core.names import check_name
from xmodal.importers.mapping import check_keys, load_yaml, number
from xmodal.ingest.signals import read_label_table
from xmodal.raw.format import (
    SPLITS,
    recording_id,
)
from xmodal.raw.objects import ObjectSet, load_objects

log = logging.getLogger("xmodal.importers")
SNAPSHOT_SPLITS = ("train", "test")  # untrained objects have sequences only (docs/raw-format.md)


@dataclass(frozen=True)
class SequenceEntry:
    split: str
    object: str
    path: Path
    name: str
    frames: Path | None  # CSV only: the folder with frames.csv and the images
    labels: Path | None = None  # a table of the object's pose over time (log clock), instead of camera frames
    pose: dict | None = None  # or the object's pose for the whole recording: x_mm, y_mm, theta_deg
    sphere: bool = False  # the object has no orientation
    span_s: tuple[float, float] | None = None  # one trial of a longer log: seconds from the log's start
    trial: int | None = None  # or the trial-th stretch of the log between pauses longer than pause_s

    @property
    def labelled_by_table(self) -> bool:
        return self.labels is not None or self.pose is not None

    def label_table(self, shift_s: float, duration_s: float, rate_hz: float) -> pd.DataFrame:
        """The recording's labels.csv rows: the table's times moved onto the imported recording's clock
        (log-clock seconds - shift_s), or the fixed pose at its first and last time. A table must cover
        the recording (to half a sample): labels are interpolated, never extrapolated."""
        if self.pose is not None:
            return pd.DataFrame({"time_s": [0.0, duration_s], **{k: [v, v] for k, v in self.pose.items()}})
        table = read_label_table(self.labels, self.sphere)
        first, last = float(table["time_s"].iloc[0]), float(table["time_s"].iloc[-1])
        slack = 0.5 / rate_hz
        if first - shift_s > slack or last - shift_s < duration_s - slack:
            hint = (
                "; its times look like seconds from the log's start, but they are read on the log's own clock "
                f"(where this recording starts at {shift_s:.3f} s)"
                if abs(shift_s) > 1e6 and abs(first) < 1e6
                else "; extend the table, or cut the recording to the table's span with span_s"
            )
            raise InputError(
                self.labels,
                f"the label table runs {first:.3f}-{last:.3f} s on the log's clock, but recording {self.name} "
                f"runs {shift_s:.3f}-{shift_s + duration_s:.3f} s: a table must cover its recording{hint}",
            )
        return table.assign(time_s=table["time_s"] - shift_s)


@dataclass(frozen=True)
class SnapshotEntry:
    split: str
    object: str
    images: tuple[Path, ...]


@dataclass(frozen=True)
class Recordings:
    path: Path
    name: str
    objects_file: Path
    objects: ObjectSet
    sequences: tuple[SequenceEntry, ...]
    snapshots: tuple[SnapshotEntry, ...]

    def used_objects(self) -> list[dict]:
        used = {e.object for e in (*self.sequences, *self.snapshots)}
        return [r for r in self.objects.to_records() if r["id"] in used]

    def inputs(self) -> list[Path]:
        frames = [e.frames for e in self.sequences if e.frames is not None]
        return [
            self.path,
            self.objects_file,
            *(e.path for e in self.sequences),
            *frames,
            *(i for s in self.snapshots for i in s.images),
        ]


def resolve(base: Path, value: object, path: Path, context: str) -> Path:
    if not isinstance(value, str) or not value:
        raise InputError(path, f"{context} must be a path, got {value!r}")
    return (base / value).resolve()


def check_object(
    path: Path, objects: ObjectSet, split: str, object_id: object, context: str, splits: tuple[str, ...]
) -> None:
    if split not in splits:
        raise InputError(path, f"{context}: split {split!r} is not one of {list(splits)}")
    try:
        obj = objects.get(str(object_id))
    except KeyError as err:
        raise InputError(path, f"{context}: object {object_id!r} is not in the objects file") from err
    # the untrained split is the generalisation test: only objects the models never train on
    if (split == "untrained") != (obj.set == "untrained"):
        raise InputError(
            path, f"{context}: object {object_id!r} has set '{obj.set}', so it cannot go into the {split} split"
        )


def parse_sequences(path: Path, entries: object, objects: ObjectSet, csv_frames: bool) -> tuple[SequenceEntry, ...]:
    if not isinstance(entries, list) or not entries:
        raise InputError(path, "'sequences' must be a non-empty list")
    base, out, names, counts, used = path.parent, [], {}, {}, {}
    for i, entry in enumerate(entries):
        context = f"sequences[{i}]"
        optional = ("name", "labels", "pose", "span_s", "trial") + (("frames",) if csv_frames else ())
        check_keys(path, entry, context, ("split", "object", "path"), optional)
        split, object_id = entry["split"], str(entry["object"])
        check_object(path, objects, split, object_id, context, SPLITS)
        sphere = objects.get(object_id).is_sphere
        labels, pose = parse_labels(path, entry, base, context, sphere)
        source = resolve(base, entry["path"], path, f"{context}.path")
        if not source.exists():
            raise InputError(path, f"{context}: {source} does not exist")
        frames = None
        if csv_frames and labels is None and pose is None:  # default: a folder named like the CSV file, next to it
            frames = (
                resolve(base, entry["frames"], path, f"{context}.frames")
                if "frames" in entry
                else source.with_suffix("")
            )
        # the twin's naming, <split>-<object>-<index>, unless the entry names the recording
        index = counts[(split, object_id)] = counts.get((split, object_id), -1) + 1
        name = check_name(str(entry.get("name", recording_id(split, object_id, index))), f"{context}.name", path)
        if (split, name) in names:
            raise InputError(
                path, f"{context}: recording name {name!r} is also used by {names[(split, name)]} in the {split} split"
            )
        names[(split, name)] = context
        span, trial = parse_part(path, entry, context)
        for other_context, other_split, other_part in used.setdefault(source, []):
            # the same stretch of a log in two splits: training meets its test
            if other_split != split and overlap((span, trial), other_part):
                log.warning(
                    "%s: %s and %s take the same stretch of %s, one into the %s and one into the %s split",
                    path, other_context, context, source, other_split, split,
                )  # fmt: skip
        used[source].append((context, split, (span, trial)))
        out.append(SequenceEntry(split, object_id, source, name, frames, labels, pose, sphere, span, trial))
    warn_incomplete_objects(path, out)
    return tuple(out)


def warn_incomplete_objects(path: Path, entries: list[SequenceEntry]) -> None:
    """The workflow trains on every training object and tests on each of them: it refuses a dataset
    where one lacks a test recording or has fewer than two training recordings (one is held out for
    validation). Said at import, where the recordings file can still be changed (docs/import.md)."""
    counts: dict[str, dict[str, int]] = {}
    for entry in entries:
        if entry.split != "untrained":
            counts.setdefault(entry.object, {"train": 0, "test": 0})[entry.split] += 1
    for object_id, count in counts.items():
        if count["test"] == 0 or count["train"] < 2:
            log.warning(
                "%s: object %s has %d training and %d test recording(s); the workflow needs at least two training "
                "recordings (one is held out for validation) and one test recording of every training object, "
                "and refuses the dataset otherwise (docs/import.md): record more, or leave %s out with data.objects",
                path, object_id, count["train"], count["test"], object_id,
            )  # fmt: skip


def overlap(part: tuple, other: tuple) -> bool:
    """Whether two parts of one log, each (span_s, trial), may share samples: spans are compared (a span
    holds its start, not its end, so contiguous spans share none), trials by index; the whole log, or a
    span against a trial, may."""
    (span, trial), (other_span, other_trial) = part, other
    if span is not None and other_span is not None:
        return span[0] < other_span[1] and other_span[0] < span[1]
    if trial is not None and other_trial is not None:
        return trial == other_trial
    return True


def parse_part(path: Path, entry: dict, context: str) -> tuple[tuple[float, float] | None, int | None]:
    """Which part of the log is the recording: `span_s` (seconds), `trial` (between pauses) or all."""
    if entry.get("span_s") is not None and entry.get("trial") is not None:
        raise InputError(path, f"{context}: give span_s (seconds) or trial (between pauses), not both")
    trial = entry.get("trial")
    if trial is not None and (isinstance(trial, bool) or not isinstance(trial, int) or trial < 0):
        raise InputError(path, f"{context}.trial must be a trial index 0, 1, ... (in time order), got {trial!r}")
    return parse_span(path, entry.get("span_s"), f"{context}.span_s"), trial


def parse_span(path: Path, value: object, context: str) -> tuple[float, float] | None:
    """`span_s: [start, end]`: the trial's part of the log, in seconds from its start (xmodal inspect shows
    them), from start up to, not including, end: contiguous spans share no sample."""
    if value is None:
        return None
    if not isinstance(value, list) or len(value) != 2:
        raise InputError(path, f"{context} must be [start, end] in seconds, got {value!r}")
    start, end = (number(path, v, context) for v in value)
    if not (math.isfinite(start) and math.isfinite(end) and 0 <= start < end):
        raise InputError(path, f"{context} must satisfy 0 <= start < end, got {value!r}")
    return start, end


def parse_labels(path: Path, entry: dict, base: Path, context: str, sphere: bool) -> tuple[Path | None, dict | None]:
    """An entry's labels without a camera: `labels: table.csv` (time_s on the log's clock, x_mm, y_mm,
    theta_deg) or `pose: {x_mm, y_mm, theta_deg}` for the whole recording (no theta_deg for a sphere)."""
    if "labels" in entry and "pose" in entry:
        raise InputError(path, f"{context}: give labels (a table over time) or pose (fixed), not both")
    if "labels" in entry:
        table = resolve(base, entry["labels"], path, f"{context}.labels")
        if not table.is_file():
            raise InputError(path, f"{context}.labels: {table} does not exist")
        return table, None
    if "pose" not in entry:
        return None, None
    keys = ("x_mm", "y_mm") if sphere else ("x_mm", "y_mm", "theta_deg")
    block = check_keys(path, entry["pose"], f"{context}.pose", keys)
    pose = {k: number(path, block[k], f"{context}.pose.{k}") for k in keys}
    if not all(math.isfinite(v) for v in pose.values()):
        raise InputError(path, f"{context}.pose: every value must be a finite number, got {block!r}")
    return None, {**pose, "theta_deg": pose.get("theta_deg", float("nan"))}


def parse_snapshots(path: Path, entries: object, objects: ObjectSet) -> tuple[SnapshotEntry, ...]:
    if not isinstance(entries, list):
        raise InputError(path, "'snapshots' must be a list")
    out, seen = [], {}
    for i, entry in enumerate(entries):
        context = f"snapshots[{i}]"
        check_keys(path, entry, context, ("split", "object", "images"))
        check_object(path, objects, entry["split"], entry["object"], context, SNAPSHOT_SPLITS)
        if not isinstance(entry["images"], str):
            raise InputError(path, f"{context}.images must be a glob pattern, got {entry['images']!r}")
        images = tuple(Path(p).resolve() for p in sorted(glob.glob(os.path.join(path.parent, entry["images"]))))
        if not images:
            raise InputError(path, f"{context}: no file matches {entry['images']!r}")
        for image in images:
            key = (entry["split"], str(entry["object"]), image.stem)
            if key in seen:
                raise InputError(path, f"{context}: snapshot name {image.stem!r} is also used by {seen[key]}")
            seen[key] = f"{context} ({image})"
        out.append(SnapshotEntry(entry["split"], str(entry["object"]), images))
    return tuple(out)


def load_recordings(path: Path | str, csv_frames: bool = False) -> Recordings:
    path = Path(path).resolve()
    raw = check_keys(
        path, load_yaml(path), "the recordings file", ("name", "objects_file", "sequences"), ("snapshots",)
    )
    if not isinstance(raw["name"], str) or not raw["name"]:
        raise InputError(path, f"'name' must be a dataset name, got {raw['name']!r}")
    objects_file = resolve(path.parent, raw["objects_file"], path, "objects_file")
    objects = load_objects(objects_file)
    return Recordings(
        path,
        raw["name"],
        objects_file,
        objects,
        parse_sequences(path, raw["sequences"], objects, csv_frames),
        parse_snapshots(path, raw.get("snapshots") or [], objects),
    )
