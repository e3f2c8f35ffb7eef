"""A mapping's field paths checked against a bag's message definitions, before any message is read:
a misspelt field names the type as ROS names it and the fields it has."""

from __future__ import annotations

from collections.abc import Iterator

from rosbags.interfaces import Nodetype

from xmodal.importers.rosmapping import ELEMENT, TopicSpec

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
