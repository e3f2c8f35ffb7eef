"""Import ROS 1 (.bag) and ROS 2 (folder, .db3, .mcap) bags into the raw format, with rosbags' AnyReader
(no ROS install needed). The mapping file says which topic and field feeds which channel."""

from __future__ import annotations

import dataclasses
import functools
import re
import struct
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import Nodetype
from rosbags.rosbag1 import ReaderError as Ros1ReaderError
from rosbags.rosbag2 import ReaderError as Ros2ReaderError
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from xmodal.core.errors import InputError
from xmodal.importers.mapping import (
    RIG_OPTIONAL,
    RIG_REQUIRED,
    Feed,
    Problems,
    Rig,
    channel_list,
    check_keys,
    load_yaml,
    number,
    parse_centre,
    parse_rig,
    parse_scalar_feeds,
    parse_tool_rotation,
    scale,
    turn_centres,
)
from xmodal.importers.recordings import SequenceEntry, load_recordings
from xmodal.importers.series import Series, select_frames
from xmodal.importers.writer import write_dataset, write_recording

IMAGE_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")
STAMPS = ("auto", "header", "receive")  # auto: header.stamp when the message has a header
# encoding -> (bytes per pixel, channel order reversed)
ENCODINGS = {"rgb8": (3, False), "bgr8": (3, True), "rgba8": (4, False), "bgra8": (4, True), "mono8": (1, False)}
# what rosbags raises on damaged bytes; decoding and unpacking errors can slip through its own wrapping
BAG_ERRORS = (AnyReaderError, Ros1ReaderError, Ros2ReaderError, UnicodeDecodeError, struct.error)


@dataclass(frozen=True)
class TopicSpec:
    topic: str
    msgtype: str
    stamp: str
    feeds: tuple[Feed, ...]


@dataclass(frozen=True)
class RosMapping:
    path: Path
    rig: Rig
    topics: tuple[TopicSpec, ...]
    image: TopicSpec | None  # None: no camera; the recordings bring label tables
    typestore_name: str
    definitions: dict = dataclasses.field(default_factory=dict)  # msg type -> its parsed definition

    @functools.cached_property
    def typestore(self):
        """Used only for bags that carry no message definitions (ROS 2 before Iron)."""
        return get_typestore(Stores(self.typestore_name))


# --- the mapping file ------------------------------------------------------------------------


def full_msgtype(name: object) -> object:
    """'geometry_msgs/WrenchStamped' (ROS 1 spelling) -> 'geometry_msgs/msg/WrenchStamped', as rosbags names types."""
    if isinstance(name, str) and name.count("/") == 1:
        package, message = name.split("/")
        return f"{package}/msg/{message}"
    return name


def parse_stamp(path: Path, block: dict, context: str) -> str:
    """auto, header, receive, or {field: path}: a time field of the message (a Time, or seconds),
    kept as 'field:<path>'."""
    stamp = block.get("stamp", "auto")
    if isinstance(stamp, dict):
        spec = check_keys(path, stamp, f"{context}.stamp", ("field",))
        if not isinstance(spec["field"], str) or not spec["field"]:
            raise InputError(path, f"{context}.stamp.field must be a field path, got {spec['field']!r}")
        return f"field:{spec['field']}"
    if stamp not in STAMPS:
        raise InputError(path, f"{context}.stamp must be one of {list(STAMPS)} or {{field: path}}, got {stamp!r}")
    return stamp


QUATERNION_OPTIONS = ("field", "fields", "centre_deg", "tool_rotation_deg")


def parse_topic(path: Path, topic: str, block: object) -> TopicSpec:
    context = f"topics.{topic}"
    check_keys(path, block, context, ("type",), ("stamp", "fields", "array", "quaternion"))
    feeds = parse_scalar_feeds(path, block["fields"], f"{context}.fields", "field") if "fields" in block else []
    if "array" in block:
        spec = check_keys(path, block["array"], f"{context}.array", ("field", "channels"), ("scale", "offset"))
        feeds.append(
            Feed(
                "array",
                str(spec["field"]),
                channel_list(path, spec["channels"], f"{context}.array.channels"),
                scale(path, spec, f"{context}.array"),
                number(path, spec.get("offset", 0.0), f"{context}.array.offset"),
            )
        )
    if "quaternion" in block:
        spec = check_keys(path, block["quaternion"], f"{context}.quaternion", ("channels",), QUATERNION_OPTIONS)
        if ("field" in spec) == ("fields" in spec):
            raise InputError(
                path, f"{context}.quaternion needs field (a Quaternion) or fields (its x, y, z, w as four scalars)"
            )
        fields = spec.get("fields")
        if fields is not None and (not isinstance(fields, list) or len(fields) != 4):
            raise InputError(path, f"{context}.quaternion.fields must list the x, y, z and w fields, got {fields!r}")
        feeds.append(
            Feed(
                "quaternion",
                str(spec["field"]) if fields is None else tuple(map(str, fields)),
                channel_list(path, spec["channels"], f"{context}.quaternion.channels", 3),
                centre_deg=parse_centre(path, spec, f"{context}.quaternion"),
                tool_rotation_deg=parse_tool_rotation(path, spec, f"{context}.quaternion"),
            )
        )
    if not feeds:
        raise InputError(path, f"{context} feeds no channel: give fields, array or quaternion")
    return TopicSpec(str(topic), full_msgtype(block["type"]), parse_stamp(path, block, context), tuple(feeds))


def parse_definitions(path: Path, block: object) -> dict:
    """`message_definitions: {pkg/msg/Type: definition}`: the .msg text of a type, or the path of a .msg
    file (relative to the mapping), for bags that carry no definition of a custom type."""
    if not isinstance(block, dict):
        raise InputError(path, f"message_definitions must map message types to definitions, got {block!r}")
    types = {}
    for name, text in block.items():
        where = f"message_definitions.{name}"
        if not isinstance(text, str) or not text.strip():
            raise InputError(path, f"{where} must be .msg text or the path of a .msg file")
        if text.strip().endswith(".msg") and "\n" not in text.strip():
            msg_file = path.parent / text.strip()
            try:
                text = msg_file.read_text()
            except OSError as err:
                raise InputError(path, f"{where}: cannot read {msg_file} ({err})") from err
        try:
            types.update(get_types_from_msg(text, full_msgtype(name)))
        except Exception as err:  # rosbags' parser raises its own error types for bad .msg text
            raise InputError(path, f"{where}: not a valid message definition ({err})") from err
    return types


def parse_image(path: Path, block: object) -> TopicSpec:
    check_keys(path, block, "image", ("topic", "type"), ("stamp",))
    msgtype = full_msgtype(block["type"])
    if msgtype not in IMAGE_TYPES:
        raise InputError(path, f"image.type must be one of {list(IMAGE_TYPES)}, got {block['type']!r}")
    return TopicSpec(str(block["topic"]), msgtype, parse_stamp(path, block, "image"), ())


def load_rosbag_mapping(path: Path | str) -> RosMapping:
    path = Path(path).resolve()
    raw = check_keys(
        path,
        load_yaml(path),
        "the mapping",
        RIG_REQUIRED + ("topics",),
        RIG_OPTIONAL + ("typestore", "image", "message_definitions"),
    )
    if not isinstance(raw["topics"], dict) or not raw["topics"]:
        raise InputError(path, "'topics' must map topic names to what they feed")
    problems = Problems(path)  # every block is checked, and all their problems reported at once
    topics = tuple(t for t in (problems.check(parse_topic, path, t, b) for t, b in raw["topics"].items()) if t)
    image = problems.check(parse_image, path, raw["image"]) if "image" in raw else None
    if ("image" in raw) != (raw.get("camera") is not None):
        problems.add("camera and image go together: give both (frames to label) or neither (label tables)")
    if image is not None and image.topic in raw["topics"]:
        problems.add(f"topic '{image.topic}' is both the image topic and a signal topic")
    fed = [(c, f"topics.{s.topic}") for s in topics for f in s.feeds for c in f.channels]
    rig = problems.check(parse_rig, path, raw, fed)
    store = raw.get("typestore", Stores.ROS2_HUMBLE.value)
    if store not in [s.value for s in Stores]:
        problems.add(f"typestore must be one of {[s.value for s in Stores]}, got {store!r}")
    definitions = problems.check(parse_definitions, path, raw.get("message_definitions", {}))
    problems.raise_any()
    return RosMapping(path, rig, topics, image, store, definitions)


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


# --- field paths against the message definitions ---------------------------------------------

# what a feed's field path must lead to, and how an error says it did not
LEAF_KINDS = {"scalar": "number", "array": "numbers", "quaternion": "quaternion"}
LEAF_WORDS = {
    "number": "not a number",
    "numbers": "not an array of numbers",
    "quaternion": "not a quaternion with x, y, z, w",
    "time": "neither a time (sec, nanosec) nor seconds",
}
MESSAGE_LEAVES = {"quaternion": {"x", "y", "z", "w"}, "time": {"sec", "nanosec"}}
TEXT_TYPES = ("string", "wstring")  # every other base type reads as a number (bool as 0 or 1)


def definition_problems(typestore, spec: TopicSpec, mapping_name: str) -> list[str]:
    """Each field path of `spec` (its feeds' and its stamp field) checked against the topic's message
    definition: a misspelt field is named with the fields its type has, not found while reading."""
    where = f"topic '{spec.topic}' ({spec.msgtype})"
    problems = []
    for purpose, dotted, leaf in field_paths(spec):
        try:
            check_path(typestore, spec.msgtype, dotted, leaf)
        except ValueError as err:
            problems.append(f"{where}, {purpose}: field {dotted!r} (in {mapping_name}) {err}")
    if spec.stamp == "header" and "header" not in type_fields(typestore, spec.msgtype):
        problems.append(
            f"{where}: the type has no header, so 'stamp: header' (in {mapping_name}) cannot apply; "
            f"its fields are {', '.join(type_fields(typestore, spec.msgtype))}"
        )
    return problems


def field_paths(spec: TopicSpec) -> Iterator[tuple[str, str, str]]:
    """(what it feeds, field path, what it must lead to) of each path the mapping gives the topic."""
    for feed in spec.feeds:
        feeds = f"channel(s) {', '.join(feed.channels)}"
        if isinstance(feed.source, tuple):  # a quaternion as four scalar fields
            yield from ((feeds, part, "number") for part in feed.source)
        else:
            yield feeds, feed.source, LEAF_KINDS[feed.kind]
    if spec.stamp.startswith("field:"):
        yield "stamp", spec.stamp.removeprefix("field:"), "time"


def type_fields(typestore, msgtype: str) -> dict[str, tuple]:
    """A message type's fields, name -> rosbags' node (kind, details), in the definition's order."""
    definition = typestore.fielddefs.get(msgtype)
    if definition is None:  # a nested type the bag does not define: the import could not decode it
        raise ValueError(f"uses {msgtype}, which the bag holds no definition of")
    return dict(definition[1])


def describe(node: tuple) -> str:
    """A field's type as a .msg file writes it: float64, geometry_msgs/msg/Vector3, float64[]."""
    kind, details = node
    if kind == Nodetype.BASE:
        return details[0]
    if kind == Nodetype.NAME:
        return details
    return f"{describe(details[0])}[]"


def check_path(typestore, msgtype: str, dotted: str, leaf: str) -> None:
    """Follow a mapping's field path (docs/import.md: `a.b`, `data[3]`, `position[joint]`,
    `transforms[parent>child]`) through the definitions; a ValueError says where it leaves them."""
    node = (Nodetype.NAME, msgtype)
    for part in dotted.split("."):
        match = ELEMENT.match(part)
        name, key = match.groups() if match else (part, None)
        if node[0] != Nodetype.NAME:
            raise ValueError(f"fails at {part!r}: the field before it is a {describe(node)}, which has no fields")
        fields = type_fields(typestore, node[1])
        if name not in fields:
            raise ValueError(f"fails at {part!r}: {node[1]} has no field {name!r}; its fields are {', '.join(fields)}")
        node = fields[name]
        if key is not None:
            if node[0] not in (Nodetype.ARRAY, Nodetype.SEQUENCE):
                raise ValueError(f"fails at {part!r}: {name} is a {describe(node)}, not an array to select from")
            node = node[1][0]
    check_leaf(typestore, node, leaf)


def check_leaf(typestore, node: tuple, leaf: str) -> None:
    """The field a path ends at must hold what its feed reads (LEAF_WORDS)."""
    if not holds(typestore, node, leaf):
        raise ValueError(f"is a {describe(node)}, {LEAF_WORDS[leaf]}{fields_hint(typestore, node)}")


def holds(typestore, node: tuple, leaf: str) -> bool:
    kind, details = node
    if kind == Nodetype.BASE:
        return details[0] not in TEXT_TYPES and leaf in ("number", "numbers", "time")
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        return leaf == "numbers" and holds(typestore, details[0], "number")
    needed = MESSAGE_LEAVES.get(leaf)  # a message type: it must have these fields
    return needed is not None and needed <= set(type_fields(typestore, details))


def fields_hint(typestore, node: tuple) -> str:
    """Where a path stops at a message: its fields, one of which it may have meant."""
    if node[0] != Nodetype.NAME:
        return ""
    return f" (its fields are {', '.join(type_fields(typestore, node[1]))})"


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


ELEMENT = re.compile(r"^(\w+)\[([^\]]+)\]$")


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
