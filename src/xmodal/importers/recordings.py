"""The recordings file: which log holds which object, split and recording name."""

from __future__ import annotations

import glob
import os
from dataclasses import dataclass
from pathlib import Path

from xmodal.core.errors import InputError
from xmodal.core.names import check_name
from xmodal.importers.mapping import check_keys, load_yaml
from xmodal.raw.format import (
    SPLITS,
    recording_id,
)
from xmodal.raw.objects import ObjectSet, load_objects

SNAPSHOT_SPLITS = ("train", "test")  # untrained objects have sequences only (docs/raw-format.md)


@dataclass(frozen=True)
class SequenceEntry:
    split: str
    object: str
    path: Path
    name: str
    frames: Path | None  # CSV only: the folder with frames.csv and the images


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
    base, out, names, counts = path.parent, [], {}, {}
    for i, entry in enumerate(entries):
        context = f"sequences[{i}]"
        check_keys(path, entry, context, ("split", "object", "path"), ("name", "frames") if csv_frames else ("name",))
        split, object_id = entry["split"], str(entry["object"])
        check_object(path, objects, split, object_id, context, SPLITS)
        source = resolve(base, entry["path"], path, f"{context}.path")
        if not source.exists():
            raise InputError(path, f"{context}: {source} does not exist")
        frames = None
        if csv_frames:  # default: a folder named like the CSV file, next to it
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
        out.append(SequenceEntry(split, object_id, source, name, frames))
    return tuple(out)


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
