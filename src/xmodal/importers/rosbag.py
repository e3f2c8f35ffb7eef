"""Import ROS 1 (.bag) and ROS 2 (folder, .db3, .mcap) bags into the raw format, with rosbags' AnyReader
(no ROS install needed). The mapping file says which topic and field feeds which channel."""

from __future__ import annotations

import dataclasses
import functools
import struct
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag1 import ReaderError as Ros1ReaderError
from rosbags.rosbag2 import ReaderError as Ros2ReaderError
from rosbags.serde import SerdeError

from xmodal.core.errors import InputError
from xmodal.importers.mapping import (
    Feed,
    Problems,
    turn_centres,
)
from xmodal.importers.message_fields import definition_problems
from xmodal.importers.recordings import SequenceEntry, load_recordings
from xmodal.importers.rosmapping import ELEMENT, RosMapping, TopicSpec, load_rosbag_mapping
from xmodal.importers.series import Series, select_frames
from xmodal.importers.writer import write_dataset, write_recording

# encoding -> (bytes per pixel, channel order reversed)
ENCODINGS = {"rgb8": (3, False), "bgr8": (3, True), "rgba8": (4, False), "bgra8": (4, True), "mono8": (1, False)}
# what rosbags raises on damaged bytes; decoding and unpacking errors can slip through its own wrapping
BAG_ERRORS = (AnyReaderError, Ros1ReaderError, Ros2ReaderError, UnicodeDecodeError, struct.error)


# --- reading a bag ---------------------------------------------------------------------------


@contextmanager
def open_bag(path: Path, typestore, definitions: dict | None = None) -> Iterator[AnyReader]:
    """An open AnyReader; a file that is not a bag, or one damaged inside, is an InputError naming it.
    `typestore` supplies the message definitions of ROS 2 bags that carry none, `definitions` those of
    custom types a bag lacks (the mapping's message_definitions)."""
    try:
        reader = AnyReader([path], default_typestore=typestore)
        reader.open()
        if definitions:
            reader.typestore.register({k: v for k, v in definitions.items() if k not in reader.typestore.types})
    except (*BAG_ERRORS, OSError) as err:
        raise InputError(path, f"not a readable ROS 1 or ROS 2 bag ({err}){storage_hint(path)}") from err
    try:
        yield reader
    except BAG_ERRORS as err:
        raise InputError(path, f"the bag is damaged ({err})") from err
    finally:
        reader.close()


def storage_hint(path: Path) -> str:
    """A ROS 2 bag folder whose metadata.yaml is lost still opens by its storage file."""
    if not path.is_dir() or (path / "metadata.yaml").exists():
        return ""
    storage = sorted(p.name for p in path.iterdir() if p.suffix in (".db3", ".mcap"))
    if not storage:
        return ""
    return f"; the folder has no metadata.yaml: give the storage file itself as the path, e.g. {path / storage[0]}"


def decode(reader: AnyReader, data: bytes, connection, bag: Path, definitions: dict) -> object:
    """One message; bytes that do not decode name the topic, and the mapping's definition where the
    type came from message_definitions (a wrong .msg reads as garbage lengths, not as damage)."""
    try:
        return reader.deserialize(data, connection.msgtype)
    except (*BAG_ERRORS, SerdeError) as err:
        where = f"topic '{connection.topic}': a {connection.msgtype} message does not decode ({err})"
        if connection.msgtype in definitions:
            raise InputError(
                bag,
                f"{where}; where the bag carries no definition of this type, the import reads it by the "
                "mapping's message_definitions: check that definition field by field (names, types, order) "
                "against the recorder's .msg",
            ) from err
        raise InputError(bag, f"{where}: the bag is damaged") from err


def check_bag(reader: AnyReader, bag: Path, mapping: RosMapping) -> None:
    """Every mapped topic is there, with the expected (and known) message type, and has messages; and
    every field path of the mapping exists in that type's definition (before any message is read)."""
    if reader.message_count == 0:
        raise InputError(bag, "the bag holds no messages")
    problems = Problems(bag)  # every topic is checked, and all their problems reported at once
    for spec in (*mapping.topics, *([mapping.image] if mapping.image else [])):
        problem = topic_problem(reader, spec, mapping.path.name)
        for found in [problem] if problem else definition_problems(reader.typestore, spec, mapping.path.name):
            problems.add(found)
    problems.raise_any()


def topic_problem(reader: AnyReader, spec: TopicSpec, mapping_name: str) -> str | None:
    """Why the bag cannot feed the topic `spec` names, or None."""
    info = reader.topics.get(spec.topic)
    if info is None:
        return f"topic '{spec.topic}' (named in {mapping_name}) is not in the bag; it has {sorted(reader.topics)}"
    if info.msgtype != spec.msgtype:
        return (
            f"topic '{spec.topic}' carries {info.msgtype or 'several message types'}, "
            f"the mapping expects {spec.msgtype}"
        )
    if spec.msgtype not in reader.typestore.types:
        return (
            f"topic '{spec.topic}': message type {spec.msgtype} is unknown (the bag holds no definition "
            f"for it): give its .msg text or file under message_definitions in {mapping_name}"
        )
    if info.msgcount == 0:
        return f"topic '{spec.topic}' has no messages"
    return None


def stamp_ns(msg: object, receive_ns: int, spec: TopicSpec, bag: Path) -> int:
    if spec.stamp.startswith("field:"):
        return field_stamp_ns(msg, spec.stamp.removeprefix("field:"), spec, bag)
    header = getattr(msg, "header", None)
    if spec.stamp == "receive" or (spec.stamp == "auto" and header is None):
        return receive_ns
    if header is None:
        raise InputError(bag, f"topic '{spec.topic}': messages have no header, so 'stamp: header' cannot apply")
    ns = int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)
    if ns == 0:
        raise InputError(
            bag, f"topic '{spec.topic}': header.stamp is zero (never set by the driver?); use 'stamp: receive'"
        )
    return ns


def field_stamp_ns(msg: object, path: str, spec: TopicSpec, bag: Path) -> int:
    """A message's own time field: a builtin Time (sec, nanosec) or a number of seconds."""
    try:
        value = field(msg, path)
    except (AttributeError, ValueError, LookupError) as err:
        raise InputError(bag, f"topic '{spec.topic}': stamp field {path!r}: {err}") from err
    if hasattr(value, "sec") and hasattr(value, "nanosec"):
        return int(value.sec) * 1_000_000_000 + int(value.nanosec)
    if isinstance(value, int | float | np.number) and np.isfinite(value):
        return round(float(value) * 1e9)
    raise InputError(bag, f"topic '{spec.topic}': stamp field {path!r} is neither a time nor seconds ({value!r})")


class AbsentElement(LookupError):
    """The selected element is not in this message (a /tf message without that transform): skip it."""


def field(msg: object, dotted: str) -> object:
    """A message field by its dotted path; a part may select an element of an array field:
    `data[3]` by index, `position[elbow_joint]` by joint name (the message's `name` list, as in
    sensor_msgs/JointState), `transforms[world>tool0]` by parent and child frame (a list of
    TransformStamped, as in tf2_msgs/TFMessage; a message without that pair is skipped)."""
    for part in dotted.split("."):
        match = ELEMENT.match(part)
        if match is None:
            msg = getattr(msg, part)
            continue
        name, key = match.groups()
        items = getattr(msg, name)
        if key.lstrip("-").isdigit():
            index = int(key)
            if not -len(items) <= index < len(items):
                raise ValueError(f"{part}: the field holds {len(items)} elements")
            msg = items[index]
        elif ">" in key:
            parent, child = (frame.strip().lstrip("/") for frame in key.split(">", 1))
            found = [
                t for t in items if (t.header.frame_id.lstrip("/"), t.child_frame_id.lstrip("/")) == (parent, child)
            ]
            if not found:
                raise AbsentElement(f"no transform {parent} > {child}")
            msg = found[0]
        else:
            names = list(getattr(msg, "name", None) or [])
            if key not in names:
                raise ValueError(f"{part}: {key!r} is not in the message's name list {names}")
            msg = items[names.index(key)]
    return msg


def raw_values(feed: Feed, msg: object) -> np.ndarray:
    if isinstance(feed.source, tuple):  # a quaternion stored as four scalar fields
        return np.array([float(field(msg, part)) for part in feed.source])
    value = field(msg, feed.source)
    if feed.kind == "scalar":
        return np.array([float(value)])
    if feed.kind == "quaternion":
        return np.array([value.x, value.y, value.z, value.w], dtype=float)
    values = np.asarray(value, dtype=float).ravel()
    if len(values) != len(feed.channels):
        raise ValueError(f"holds {len(values)} values, the mapping lists {len(feed.channels)} channels")
    return values


def topic_series(
    spec: TopicSpec, bag: Path, times: list[int], samples: list[list[np.ndarray]], ref_ns: int, received: list[int]
) -> Series:
    """Stack one topic's samples per feed and turn them into channel values (scale, quaternion -> angles).
    times: the stamps it is read by; received: the bag's receive times, the clock spans count on."""
    where = f"topic '{spec.topic}'"
    if not times:
        raise InputError(bag, f"{where} has no messages")
    try:
        values = np.hstack([feed.finish(np.stack([s[j] for s in samples])) for j, feed in enumerate(spec.feeds)])
    except ValueError as err:
        raise InputError(bag, f"{where}: {err}") from err
    channels = tuple(c for feed in spec.feeds for c in feed.channels)
    times_s = (np.array(times, dtype=np.int64) - ref_ns) / 1e9
    received_s = (np.array(received, dtype=np.int64) - ref_ns) / 1e9
    return Series(bag, where, times_s, values, channels, turn_centres(spec.feeds), received_s)


@dataclass
class TopicSamples:
    """What one pass over a bag gathers for one signal topic."""

    spec: TopicSpec
    times: list[int] = dataclasses.field(default_factory=list)
    received: list[int] = dataclasses.field(default_factory=list)  # receive times: the clock of spans
    values: list[list[np.ndarray]] = dataclasses.field(default_factory=list)
    # the first problem of each feed (by its channels) and of the stamp: each wrong field is named once
    problems: dict[tuple[str, ...], str] = dataclasses.field(default_factory=dict)
    absent: str | None = None  # why some messages lacked a selected element (they are skipped)

    def add(self, msg: object, receive_ns: int, bag: Path) -> None:
        values = []
        for feed in self.spec.feeds:
            try:
                values.append(raw_values(feed, msg))
            except AbsentElement as err:
                self.absent = str(err)
                return
            except (AttributeError, TypeError, ValueError) as err:
                where = f"topic '{self.spec.topic}' ({self.spec.msgtype}), channel(s) {', '.join(feed.channels)}"
                self.problems.setdefault(feed.channels, f"{where}: {err}")
        try:
            stamp = stamp_ns(msg, receive_ns, self.spec, bag)
        except InputError as err:
            self.problems.setdefault(("stamp",), err.problem)  # a tuple: no channel can be called so
            return
        if len(values) == len(self.spec.feeds):
            self.values.append(values)
            self.times.append(stamp)
            self.received.append(receive_ns)

    def series(self, bag: Path, ref_ns: int, problems: Problems) -> Series | None:
        for problem in self.problems.values():
            problems.add(problem)
        if self.problems:
            return None
        if self.absent is not None and not self.times:
            problems.add(f"topic '{self.spec.topic}': {self.absent} in any of its messages")
            return None
        return problems.check(topic_series, self.spec, bag, self.times, self.values, ref_ns, self.received)


def read_signals(reader: AnyReader, bag: Path, mapping: RosMapping, ref_ns: int) -> list[Series]:
    """One pass over the signal topics; times in seconds from ref_ns (ns arithmetic keeps the precision).
    Every topic is read to its end, and every problem found is named in one error."""
    topics = {s.topic: TopicSamples(s) for s in mapping.topics}
    connections = [c for c in reader.connections if c.topic in topics]
    for connection, receive_ns, data in reader.messages(connections=connections):
        topics[connection.topic].add(decode(reader, data, connection, bag, mapping.definitions), receive_ns, bag)
    problems = Problems(bag)
    series = [t.series(bag, ref_ns, problems) for t in topics.values()]
    problems.raise_any()
    return series


def image_rgb(msg: object, bag: Path, topic: str) -> np.ndarray:
    """sensor_msgs Image (rgb8, bgr8, rgba8, bgra8, mono8) or CompressedImage -> RGB uint8 (h, w, 3)."""
    if msg.__msgtype__ == "sensor_msgs/msg/CompressedImage":
        bgr = cv2.imdecode(np.asarray(msg.data, dtype=np.uint8), cv2.IMREAD_COLOR)
        if bgr is None:
            raise InputError(bag, f"topic '{topic}': a compressed frame ({msg.format}) cannot be decoded")
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    if msg.encoding not in ENCODINGS:
        raise InputError(
            bag, f"topic '{topic}': image encoding '{msg.encoding}' is not supported; use one of {list(ENCODINGS)}"
        )
    depth, reverse = ENCODINGS[msg.encoding]
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    data = np.asarray(msg.data, dtype=np.uint8)
    if step < w * depth or data.size < h * step:
        raise InputError(
            bag, f"topic '{topic}': image data ({data.size} bytes, step {step}) is too short for {w}x{h} {msg.encoding}"
        )
    pixels = data[: h * step].reshape(h, step)[:, : w * depth].reshape(h, w, depth)
    if depth == 1:
        return np.repeat(pixels, 3, axis=2)
    return np.ascontiguousarray(pixels[..., 2::-1] if reverse else pixels[..., :3])


def camera_frames(
    reader: AnyReader, bag: Path, spec: TopicSpec, ref_ns: int, definitions: dict
) -> Iterator[tuple[float, object]]:
    """(time, loader) per image message; decoding waits until the frame is selected."""
    connections = [c for c in reader.connections if c.topic == spec.topic]
    for connection, receive_ns, data in reader.messages(connections=connections):
        msg = decode(reader, data, connection, bag, definitions)
        yield (stamp_ns(msg, receive_ns, spec, bag) - ref_ns) / 1e9, functools.partial(image_rgb, msg, bag, spec.topic)


def import_bag(entry: SequenceEntry, directory: Path, mapping: RosMapping) -> None:
    bag = entry.path
    with open_bag(bag, mapping.typestore, mapping.definitions) as reader:
        check_bag(reader, bag, mapping)
        ref_ns = reader.start_time
        write_recording(
            entry,
            directory,
            read_signals(reader, bag, mapping, ref_ns),
            mapping.rig,
            bag,
            ref_ns / 1e9,  # label tables count on the bag's clock, in seconds
            lambda start, end: select_frames(
                camera_frames(reader, bag, mapping.image, ref_ns, mapping.definitions),
                (start, end),
                mapping.rig,
                bag,
                f"topic '{mapping.image.topic}'",
            ),
        )


def import_rosbag(mapping_path: Path | str, recordings_path: Path | str, out: Path | str) -> dict:
    """Convert every bag listed in the recordings file into the raw dataset `out` (all or nothing)."""
    mapping = load_rosbag_mapping(mapping_path)
    recordings = load_recordings(recordings_path)
    return write_dataset(out, mapping.path, mapping.rig, recordings, "rosbag", lambda e, d: import_bag(e, d, mapping))
