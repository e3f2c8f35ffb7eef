"""The mapping file of a ROS bag import: which topic and field (a message path) feeds which channel,
the image topic, the stamps and the message definitions a bag may lack (docs/import.md)."""

from __future__ import annotations

import dataclasses
import functools
import re
from dataclasses import dataclass
from pathlib import Path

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
)

IMAGE_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")
STAMPS = ("auto", "header", "receive")  # auto: header.stamp when the message has a header
# one element of an array field in a mapping's field path: name[index], name[joint], transforms[parent>child]
ELEMENT = re.compile(r"^(\w+)\[([^\]]+)\]$")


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
