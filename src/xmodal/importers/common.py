"""What the ROS-bag and CSV importers share: the mapping's rig block, channel feeds, resampling onto
a uniform grid, camera-frame selection, the recordings file and the atomic write of the dataset."""

from __future__ import annotations

import glob
import logging
import os
import re
from collections.abc import Callable, Hashable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from scipy.spatial.transform import Rotation

from xmodal.channels import CHANNEL_NAMES, TIME_COLUMN
from xmodal.errors import InputError
from xmodal.objects import ObjectSet, load_objects
from xmodal.rawformat import (
    SPLITS,
    atomic_directory,
    dataset_metadata,
    read_image,
    read_metadata,
    recording_id,
    sequence_shard,
    snapshot_shard,
    write_image,
    write_metadata,
)

log = logging.getLogger("xmodal.importers")
CAMERA_KEYS = ("model", "width_px", "height_px", "fovy_deg", "height_mm")
DEFAULT_MAX_GAP_S = 0.1  # a sensor silent for longer than this would be interpolated across: refuse it
SNAPSHOT_SPLITS = ("train", "test")  # untrained objects have sequences only (docs/raw-format.md)
NAME_PATTERN = re.compile(r"^[A-Za-z0-9_.-]+$")


# --- YAML and key checks ---------------------------------------------------------------------


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys: a channel listed twice must not silently win."""


def _mapping_without_duplicates(loader: _StrictLoader, node: yaml.MappingNode) -> dict:
    loader.flatten_mapping(node)
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node)
        if not isinstance(key, Hashable):  # construct_mapping reports those itself
            continue
        if key in seen:
            raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=True)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_duplicates)


def load_yaml(path: Path) -> dict:
    try:
        raw = yaml.load(path.read_text(), Loader=_StrictLoader)
    except (OSError, yaml.YAMLError) as err:
        raise InputError(path, f"cannot read the YAML file ({err})") from err
    if not isinstance(raw, dict):
        raise InputError(path, "must be a YAML mapping")
    return raw


def check_keys(path: Path, block: object, context: str, required: Iterable[str] = (), optional: Iterable[str] = ()) -> dict:
    """`block` must be a mapping with all `required` keys and nothing beyond `optional`: typos fail loudly."""
    required, optional = tuple(required), tuple(optional)
    if not isinstance(block, dict):
        raise InputError(path, f"{context} must be a mapping, got {block!r}")
    missing = [k for k in required if k not in block]
    if missing:
        raise InputError(path, f"{context} lacks the key(s) {missing}")
    unknown = sorted(str(k) for k in set(block) - set(required) - set(optional))
    if unknown:
        raise InputError(path, f"{context} has unknown key(s) {unknown}; allowed: {sorted(required + optional)}")
    return block


def positive(path: Path, value: object, context: str) -> float:
    """The value itself (an int stays an int in dataset.yaml), once checked."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
        raise InputError(path, f"{context} must be a positive number, got {value!r}")
    return value


def number(path: Path, value: object, context: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(path, f"{context} must be a number, got {value!r}")
    return float(value)


# --- the rig block of a mapping file ---------------------------------------------------------


@dataclass(frozen=True)
class Rig:
    """Output rates, camera and box: what every recording of one rig shares."""

    rate_hz: float
    frame_rate_hz: float
    camera: dict
    box: dict
    max_gap_s: float


RIG_REQUIRED = ("rate_hz", "frame_rate_hz", "camera", "box")
RIG_OPTIONAL = ("max_gap_s",)


def parse_rig(path: Path, raw: dict) -> Rig:
    camera = check_keys(path, raw["camera"], "camera", CAMERA_KEYS)
    if camera["model"] != "pinhole":
        raise InputError(path, f"camera.model must be 'pinhole', got {camera['model']!r}")
    for key in CAMERA_KEYS[1:]:
        positive(path, camera[key], f"camera.{key}")
    box = check_keys(path, raw["box"], "box", ("inner_mm",))
    inner = box["inner_mm"]
    if not isinstance(inner, list) or len(inner) != 3:
        raise InputError(path, f"box.inner_mm must be [x, y, z], got {inner!r}")
    for value in inner:
        positive(path, value, "box.inner_mm")
    return Rig(
        rate_hz=positive(path, raw["rate_hz"], "rate_hz"),
        frame_rate_hz=positive(path, raw["frame_rate_hz"], "frame_rate_hz"),
        camera=dict(camera),
        box={"inner_mm": list(inner)},
        max_gap_s=positive(path, raw.get("max_gap_s", DEFAULT_MAX_GAP_S), "max_gap_s"),
    )


# --- channel feeds ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Feed:
    """One source of channels: a scalar field, an array (element-wise) or a quaternion (-> yaw, pitch, roll).

    `source` is a message field path (ROS) or a column name / list of columns (CSV).
    """

    kind: str  # "scalar", "array" or "quaternion"
    source: str | tuple[str, ...]
    channels: tuple[str, ...]
    scale: float = 1.0
    offset: float = 0.0
    centre_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)  # quaternion only: see quaternion_to_ypr

    def finish(self, raw: np.ndarray) -> np.ndarray:
        """(n, k) raw values -> (n, len(channels)) channel values in the channels' units."""
        if self.kind == "quaternion":
            return quaternion_to_ypr(raw, self.centre_deg)
        return raw * self.scale + self.offset


def parse_centre(path: Path, spec: dict, context: str) -> tuple[float, float, float]:
    """Optional `centre_deg: [yaw, pitch, roll]` of a quaternion feed (default 0, 0, 0)."""
    centre = spec.get("centre_deg", [0.0, 0.0, 0.0])
    if not isinstance(centre, list) or len(centre) != 3:
        raise InputError(path, f"{context}.centre_deg must be [yaw, pitch, roll] in degrees, got {centre!r}")
    return tuple(number(path, c, f"{context}.centre_deg") for c in centre)


def parse_scalar_feeds(path: Path, block: object, context: str, key: str) -> list[Feed]:
    """`channel: name` or `channel: {<key>: name, scale: s, offset: o}`; value = raw * scale + offset."""
    if not isinstance(block, dict):
        raise InputError(path, f"{context} must map channel names to {key}s, got {block!r}")
    feeds = []
    for channel, spec in block.items():  # unknown channel names fail in check_coverage
        where = f"{context}.{channel}"
        if isinstance(spec, str):
            spec = {key: spec}
        spec = check_keys(path, spec, where, (key,), ("scale", "offset"))
        if not isinstance(spec[key], str) or not spec[key]:
            raise InputError(path, f"{where}.{key} must be a name, got {spec[key]!r}")
        feeds.append(Feed("scalar", spec[key], (str(channel),), number(path, spec.get("scale", 1.0), f"{where}.scale"),
                          number(path, spec.get("offset", 0.0), f"{where}.offset")))
    return feeds


def channel_list(path: Path, value: object, context: str, length: int | None = None) -> tuple[str, ...]:
    if not isinstance(value, list) or not value or not all(isinstance(c, str) for c in value):
        raise InputError(path, f"{context} must be a list of channel names, got {value!r}")
    if length is not None and len(value) != length:
        raise InputError(path, f"{context} must list {length} channels, got {len(value)}")
    return tuple(value)


def check_coverage(path: Path, feeds: list[tuple[str, str]]) -> None:
    """Every one of the 30 channels fed exactly once; `feeds` holds (channel, where it comes from)."""
    fed: dict[str, str] = {}
    for channel, source in feeds:
        if channel not in CHANNEL_NAMES:
            raise InputError(path, f"'{channel}' (in {source}) is not one of the 30 channels {CHANNEL_NAMES}")
        if channel in fed:
            raise InputError(path, f"channel '{channel}' is fed twice: by {fed[channel]} and by {source}")
        fed[channel] = source
    missing = [c for c in CHANNEL_NAMES if c not in fed]
    if missing:
        raise InputError(path, f"channel(s) {missing} are not fed by the mapping; every channel needs exactly one source")


def quaternion_to_ypr(quat_xyzw: np.ndarray, centre_deg=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(n, 4) x, y, z, w -> (n, 3) intrinsic ZYX yaw, pitch, roll in degrees, unwrapped over time.

    Unwrapping keeps an angle continuous where it crosses ±180° (a gripper pointing down sits at
    roll ≈ 180°): interpolation and min-max scaling would otherwise see a 360° jump. Each recording
    is then shifted by whole turns so that its median lies within ±180° of `centre_deg`: the same
    pose gets the same number in every recording, whichever side of ±180° the recording starts on.
    """
    norms = np.linalg.norm(quat_xyzw, axis=1)
    if not (norms > 1e-9).all():
        raise ValueError(f"zero quaternion at sample {int(np.argmin(norms))}")
    ypr = np.unwrap(Rotation.from_quat(quat_xyzw).as_euler("ZYX", degrees=True), period=360.0, axis=0)
    turns = np.round((np.median(ypr, axis=0) - np.asarray(centre_deg, dtype=float)) / 360.0)
    return ypr - 360.0 * turns


# --- time series and the uniform grid --------------------------------------------------------


@dataclass(frozen=True)
class Series:
    """Samples of some channels on one clock; `where` (a file) and `what` (topic, column) name it in errors."""

    where: Path
    what: str
    times: np.ndarray  # seconds, strictly increasing, on the recording's clock
    values: np.ndarray  # (n, len(channels))
    channels: tuple[str, ...]


def check_series(series: Series, max_gap_s: float) -> None:
    t, where, what = series.times, series.where, series.what
    if len(t) < 2:
        raise InputError(where, f"{what}: {len(t)} sample(s); need at least 2")
    if not np.isfinite(t).all():
        raise InputError(where, f"{what}: NaN/inf timestamp at sample {int(np.argmin(np.isfinite(t)))}")
    dt = np.diff(t)
    if (dt <= 0).any():
        i = int(np.argmax(dt <= 0)) + 1
        raise InputError(where, f"{what}: timestamps out of order: sample {i} at {t[i]:.6f} s is not after sample {i - 1} at {t[i - 1]:.6f} s")
    if dt.max() > max_gap_s:
        i = int(np.argmax(dt))
        raise InputError(where, f"{what}: gap of {dt[i]:.3f} s after {t[i]:.3f} s, longer than max_gap_s ({max_gap_s} s)")
    bad = ~np.isfinite(series.values)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise InputError(where, f"{what}: NaN/inf value for channel '{series.channels[col]}' at sample {row}")


def resample(series: list[Series], rate_hz: float, where: Path) -> tuple[float, float, pd.DataFrame]:
    """Interpolate every channel onto one grid at rate_hz over the span all sources cover.

    Returns the span (start, end) on the sources' clock and the signals with time_s from the start.
    """
    start, end = max(s.times[0] for s in series), min(s.times[-1] for s in series)
    n = int(np.floor((end - start) * rate_hz + 1e-9)) + 1 if end > start else 0
    if n < 2:
        spans = ", ".join(f"{s.what} {s.times[0]:.3f}-{s.times[-1]:.3f} s" for s in series)
        raise InputError(where, f"the signal sources do not overlap in time ({spans})")
    grid = start + np.arange(n) / rate_hz
    columns = {TIME_COLUMN: grid - start}
    for s in series:
        for j, channel in enumerate(s.channels):
            columns[channel] = np.interp(grid, s.times, s.values[:, j])
    return start, end, pd.DataFrame({c: columns[c] for c in [TIME_COLUMN, *CHANNEL_NAMES]})


def select_frames(frames: Iterable[tuple[float, Callable[[], np.ndarray]]], span: tuple[float, float], rig: Rig,
                  where: Path, what: str) -> Iterator[tuple[float, np.ndarray]]:
    """Yield (time_s from span start, RGB) for the frames inside the span, about frame_rate_hz apart.

    `frames` yields (time, loader) so that skipped frames are never decoded. A kept frame follows
    the previous one by at least 3/4 of a frame period: a faster camera is thinned, jitter is kept.
    """
    start, end = span
    period = 1.0 / rig.frame_rate_hz
    min_step = 0.75 * period
    previous, last_kept, kept = -np.inf, -np.inf, 0
    for t, load in frames:
        if not np.isfinite(t):
            raise InputError(where, f"{what}: a frame has no valid timestamp ({t})")
        if t <= previous:
            raise InputError(where, f"{what}: frame timestamps out of order ({t:.6f} s after {previous:.6f} s)")
        previous = t
        if t < start or t > end or t - last_kept < min_step:
            continue
        rgb = load()
        want = (int(rig.camera["height_px"]), int(rig.camera["width_px"]), 3)
        if rgb.shape != want:
            raise InputError(where, f"{what}: frame at {t:.3f} s is {rgb.shape[1]}x{rgb.shape[0]} px, the camera block says "
                                    f"{want[1]}x{want[0]} (rectify or crop the frames to the camera described)")
        # the labels come from these frames: every part of the signals needs one within a few periods
        reach = start if kept == 0 else last_kept
        if t - reach > 3 * period:
            raise InputError(where, f"{what}: no camera frame between {reach - start:.3f} and {t - start:.3f} s of the signals "
                                    f"(more than 3 frame periods), so windows there would have no label")
        last_kept, kept = t, kept + 1
        yield t - start, rgb
    if kept == 0:
        raise InputError(where, f"{what}: no camera frame inside the span of the signals ({start:.3f}-{end:.3f} s)")
    if end - last_kept > 3 * period:
        raise InputError(where, f"{what}: the camera stops at {last_kept - start:.3f} s, the signals at {end - start:.3f} s; "
                                f"windows at the end would have no label")


# --- the recordings file ---------------------------------------------------------------------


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
        return [self.path, self.objects_file, *(e.path for e in self.sequences), *frames, *(i for s in self.snapshots for i in s.images)]


def resolve(base: Path, value: object, path: Path, context: str) -> Path:
    if not isinstance(value, str) or not value:
        raise InputError(path, f"{context} must be a path, got {value!r}")
    return (base / value).resolve()


def check_object(path: Path, objects: ObjectSet, split: str, object_id: object, context: str, splits: tuple[str, ...]) -> None:
    if split not in splits:
        raise InputError(path, f"{context}: split {split!r} is not one of {list(splits)}")
    try:
        obj = objects.get(str(object_id))
    except KeyError as err:
        raise InputError(path, f"{context}: object {object_id!r} is not in the objects file") from err
    # the untrained split is the generalisation test: only objects the models never train on
    if (split == "untrained") != (obj.set == "untrained"):
        raise InputError(path, f"{context}: object {object_id!r} has set '{obj.set}', so it cannot go into the {split} split")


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
            frames = resolve(base, entry["frames"], path, f"{context}.frames") if "frames" in entry else source.with_suffix("")
        # the twin's naming, <split>-<object>-<index>, unless the entry names the recording
        index = counts[(split, object_id)] = counts.get((split, object_id), -1) + 1
        name = str(entry.get("name", recording_id(split, object_id, index)))
        if not NAME_PATTERN.match(name):
            raise InputError(path, f"{context}.name {name!r} may hold only letters, digits, '_', '.' and '-'")
        if (split, name) in names:
            raise InputError(path, f"{context}: recording name {name!r} is also used by {names[(split, name)]} in the {split} split")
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
    raw = check_keys(path, load_yaml(path), "the recordings file", ("name", "objects_file", "sequences"), ("snapshots",))
    if not isinstance(raw["name"], str) or not raw["name"]:
        raise InputError(path, f"'name' must be a dataset name, got {raw['name']!r}")
    objects_file = resolve(path.parent, raw["objects_file"], path, "objects_file")
    objects = load_objects(objects_file)
    return Recordings(path, raw["name"], objects_file, objects, parse_sequences(path, raw["sequences"], objects, csv_frames),
                      parse_snapshots(path, raw.get("snapshots") or [], objects))


# --- writing the dataset ---------------------------------------------------------------------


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
    return dataset_metadata(recordings.name, source, rig.rate_hz, rig.frame_rate_hz, recordings.used_objects(),
                            dict(recordings.objects.shape_classes), rig.box["inner_mm"], rig.camera)


def copy_snapshots(root: Path, entry: SnapshotEntry, rig: Rig) -> None:
    """Re-encode each still as PNG (the labeller reads *.png), after checking it matches the camera."""
    shard = snapshot_shard(root, entry.split, entry.object)
    shard.mkdir(parents=True, exist_ok=True)
    want = (int(rig.camera["height_px"]), int(rig.camera["width_px"]), 3)
    for image_path in entry.images:
        rgb = read_image(image_path)
        if rgb.shape != want:
            raise InputError(image_path, f"snapshot is {rgb.shape[1]}x{rgb.shape[0]} px, the camera block says {want[1]}x{want[0]}")
        write_image(shard / f"{image_path.stem}.png", rgb)


def write_dataset(out: Path | str, mapping_path: Path, rig: Rig, recordings: Recordings, source: str,
                  import_sequence: Callable[[SequenceEntry, Path], None]) -> dict:
    """Write the whole raw dataset to `out` atomically; `import_sequence(entry, folder)` writes one
    recording folder (rawformat.write_sequence). Returns counts for the caller to report."""
    out = Path(out)
    check_output(out, [mapping_path, *recordings.inputs()])
    with atomic_directory(out) as scratch:
        for entry in recordings.sequences:
            directory = sequence_shard(scratch, entry.split, entry.object) / entry.name
            import_sequence(entry, directory)
            log.info("%s -> %s/%s/%s: %d frames", entry.path, entry.split, entry.object, entry.name,
                     len(pd.read_csv(directory / "frames.csv")))
        for snapshots in recordings.snapshots:
            copy_snapshots(scratch, snapshots, rig)
        write_metadata(scratch / "dataset.yaml", metadata(recordings, rig, source))
        read_metadata(scratch / "dataset.yaml")
    return {"out": str(out), "sequences": len(recordings.sequences), "snapshots": sum(len(s.images) for s in recordings.snapshots)}
