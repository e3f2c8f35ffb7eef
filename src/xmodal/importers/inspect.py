"""`xmodal inspect`: what a bag or a CSV log holds, to write its mapping from.

A bag: per topic its message type, message count, rate, time span (bag receive times), pauses
(silences longer than the default pause_s, where `trial: k` in a recordings file cuts the log), the
elements a mapping selects by name (a JointState's joints, a TFMessage's frame pairs), how far header
stamps lie from the receive clock, and a type the bag holds no definition of. A CSV log: per column
its type, count and range; a column that strictly increases (a time candidate) also gets its rate in
its own unit, its span from the first row (span_s's clock) and its raw first value. Nothing is converted.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from rosbags.interfaces import Nodetype
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, get_typestore

from xmodal.core.errors import InputError
from xmodal.importers.csv import read_table
from xmodal.importers.mapping import DEFAULT_PAUSE_S
from xmodal.importers.rosbag import BAG_ERRORS, open_bag

BAG_SUFFIXES = (".bag", ".db3", ".mcap")  # ROS 1 bags, ROS 2 storage files; a ROS 2 bag may be a folder


def inspect_log(path: Path | str) -> pd.DataFrame:
    """One row per topic (a bag: a .bag, .db3 or .mcap file, or a folder) or per column (any other
    file: a CSV log, whatever its suffix, as `xmodal import-csv` reads it)."""
    path = Path(path)
    if not path.exists():
        raise InputError(path, "does not exist")
    if path.is_dir() or path.suffix.lower() in BAG_SUFFIXES:
        return inspect_bag(path)
    return inspect_csv(path)


ELEMENT_SAMPLE = 100  # messages per topic read for its elements: transforms come and go between messages
STAMP_SAMPLE = 300  # messages per topic read for its header stamps: enough for their offset, fast on big bags
NAMED_TYPES = ("sensor_msgs/msg/JointState", "tf2_msgs/msg/TFMessage", "tf/msg/tfMessage")
# what rosbags raises on a message that does not decode; inspect lists what it can, the import judges
UNREADABLE = (*BAG_ERRORS, SerdeError, KeyError, ValueError, IndexError)


def elements(msg: object, seen: dict[str, None]) -> None:
    """What a mapping can select by name (docs/import.md): a JointState's joints, a TFMessage's
    `parent>child` frame pairs; added to `seen` in order."""
    for name in getattr(msg, "name", None) or []:
        seen.setdefault(str(name))
    for transform in getattr(msg, "transforms", None) or []:
        seen.setdefault(f"{transform.header.frame_id.lstrip('/')}>{transform.child_frame_id.lstrip('/')}")


def unnamed_hint(msgtype: str, unreadable: bool) -> str:
    """What to write where a JointState names no joints (a driver leaving `name` empty)."""
    if msgtype == "sensor_msgs/msg/JointState" and not unreadable:
        return "(no joint names: select by index, e.g. position[0])"
    return ""


@dataclass
class TopicLook:
    """What inspect gathers of one topic: every receive time, and from its first messages the names a
    mapping selects and how far header stamps lie from the receive clock."""

    msgtype: str
    defined: bool  # the bag (or the default typestore) holds the type's definition
    has_header: bool
    received: list[int] = field(default_factory=list)
    named: dict[str, None] = field(default_factory=dict)
    offsets_ns: list[int] = field(default_factory=list)  # header stamp - receive time, of stamps that are set
    zero_stamps: int = 0
    unreadable: bool = False

    def wants(self) -> bool:
        """Whether the message just received is one to decode: decoding is what makes a big bag slow."""
        if not self.defined or self.unreadable:
            return False
        count = len(self.received)
        return (self.msgtype in NAMED_TYPES and count <= ELEMENT_SAMPLE) or (self.has_header and count <= STAMP_SAMPLE)

    def read(self, msg: object, receive_ns: int) -> None:
        if self.msgtype in NAMED_TYPES and len(self.received) <= ELEMENT_SAMPLE:
            elements(msg, self.named)
        if not self.has_header:
            return
        stamp_ns = int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)
        if stamp_ns == 0:
            self.zero_stamps += 1
        else:
            self.offsets_ns.append(stamp_ns - receive_ns)

    def stamp_offset_s(self) -> float:
        return median_s(self.offsets_ns) if self.offsets_ns else np.nan

    def notes(self) -> str:
        notes = []
        if not self.defined:
            notes.append(
                f"the bag holds no definition of {self.msgtype}: a mapping needs it under message_definitions "
                "(docs/import.md)"
            )
        if self.unreadable:
            notes.append("its messages do not decode with the bag's definition")
        if self.offsets_ns:
            notes.append(offset_note(self.offsets_ns))
        if self.zero_stamps:
            read = self.zero_stamps + len(self.offsets_ns)
            notes.append(f"{self.zero_stamps} of {read} header stamps read are zero (unset): use stamp: receive")
        return "; ".join(notes)


def median_s(offsets_ns: list[int]) -> float:
    """Median of header stamp - receive time, in seconds: where a header-stamped topic's clock lies."""
    return float(np.median(np.array(offsets_ns, dtype=np.int64))) / 1e9


def offset_note(offsets_ns: list[int]) -> str:
    """'header stamps run 31536000.002 s behind the receive clock (...)': the import reads such a topic
    by its stamps, so they decide the clock a label table counts on (docs/import.md)."""
    median = median_s(offsets_ns)
    spread = f"median of {len(offsets_ns)} messages; spread {(max(offsets_ns) - min(offsets_ns)) / 1e9:.3f} s"
    if abs(median) < 0.0005:  # what would print as "0.000 s ahead"
        return f"header stamps agree with the receive clock to 1 ms ({spread})"
    side = "behind" if median < 0 else "ahead of"
    return f"header stamps run {abs(median):.3f} s {side} the receive clock ({spread})"


def has_header(typestore, msgtype: str) -> bool:
    definition = typestore.fielddefs.get(msgtype)
    return definition is not None and dict(definition[1]).get("header") == (Nodetype.NAME, "std_msgs/msg/Header")


def inspect_bag(path: Path) -> pd.DataFrame:
    with open_bag(path, get_typestore(Stores.ROS2_HUMBLE)) as reader:
        store = reader.typestore
        looks = {
            c.topic: TopicLook(c.msgtype, c.msgtype in store.types, has_header(store, c.msgtype))
            for c in reader.connections
        }
        for connection, receive_ns, data in reader.messages():
            look = looks[connection.topic]
            look.received.append(receive_ns)
            if look.wants():
                try:
                    look.read(reader.deserialize(data, connection.msgtype), receive_ns)
                except UNREADABLE:
                    look.unreadable = True
        start = reader.start_time
    return pd.DataFrame([topic_row(topic, looks[topic], start) for topic in sorted(looks)])


def topic_row(topic: str, look: TopicLook, start_ns: int) -> dict:
    """One topic's line: times on the bag's receive clock from its first message, the clock of span_s."""
    t = (np.array(look.received, dtype=np.int64) - start_ns) / 1e9
    return {
        "topic": topic,
        "type": look.msgtype,
        "messages": len(t),
        "rate_hz": (len(t) - 1) / (t[-1] - t[0]) if len(t) > 1 and t[-1] > t[0] else np.nan,
        "first_s": t[0] if len(t) else np.nan,
        "last_s": t[-1] if len(t) else np.nan,
        f"pauses_over_{DEFAULT_PAUSE_S:g}_s": int((np.diff(t) > DEFAULT_PAUSE_S).sum()),
        "stamp_minus_receive_s": look.stamp_offset_s(),
        "elements": ", ".join(look.named) or unnamed_hint(look.msgtype, look.unreadable),
        "notes": look.notes(),
    }


def headerless(path: Path) -> bool:
    """Whether the file's first row is data, not a header: every field in it reads as a number."""
    first = read_table(path, None, rows=1, header=False)
    return all(pd.api.types.is_numeric_dtype(first[c]) for c in first.columns)


def inspect_csv(path: Path) -> pd.DataFrame:
    """Per column: type, count, range and a time candidate's rate. A file whose first row is data
    (no header) is read without one: its columns are listed by index (0, 1, …), the positions a
    mapping's `column_names` names in order (docs/import.md)."""
    table = read_table(path)
    if headerless(path):
        table = read_table(path, tuple(str(k) for k in range(table.shape[1])))
    rows = []
    for column in table.columns:
        values = table[column]
        numeric = pd.api.types.is_numeric_dtype(values) and not pd.api.types.is_bool_dtype(values)
        v = values.to_numpy(dtype=float) if numeric else None
        increasing = numeric and len(v) > 1 and bool(np.all(np.diff(v) > 0))
        rows.append(
            {
                "column": column,
                "type": str(values.dtype),
                "values": int(values.notna().sum()),
                "min": np.nanmin(v) if numeric and len(v) else np.nan,
                "max": np.nanmax(v) if numeric and len(v) else np.nan,
                **(time_candidate(v) if increasing else NO_TIME),
            }
        )
    return pd.DataFrame(rows)


NO_TIME = {"rate_per_unit": np.nan, "span_from_first_row": "", "first_raw": np.nan}


def time_candidate(v: np.ndarray) -> dict:
    """A column that strictly increases, in its own unit (seconds once the mapping's time.scale applies):
    its rate in samples per unit; its span counted from the first row, the clock span_s counts on; and
    its raw first value, where that clock's 0 lies on the log's own clock (the one label tables use)."""
    return {
        "rate_per_unit": (len(v) - 1) / (v[-1] - v[0]),
        "span_from_first_row": f"0 – {v[-1] - v[0]:.3f}",
        "first_raw": v[0],
    }
