"""`xmodal inspect`: what a bag or a CSV log holds, to write its mapping from.

A bag: per topic its message type, message count, rate, time span (bag receive times), pauses
(silences longer than the default pause_s, where `trial: k` in a recordings file cuts the log) and
the elements a mapping selects by name: a JointState's joints, a TFMessage's frame pairs. A CSV
log: per column its type, count and range; a column that strictly increases (a time candidate) also
gets its rate in its own unit. Nothing is converted.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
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
NAMED_TYPES = ("sensor_msgs/msg/JointState", "tf2_msgs/msg/TFMessage", "tf/msg/tfMessage")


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


def inspect_bag(path: Path) -> pd.DataFrame:
    with open_bag(path, get_typestore(Stores.ROS2_HUMBLE)) as reader:
        stamps: dict[str, list[int]] = {c.topic: [] for c in reader.connections}
        types = {c.topic: c.msgtype for c in reader.connections}
        named: dict[str, dict[str, None]] = {topic: {} for topic in stamps}
        unreadable: set[str] = set()
        for connection, receive_ns, data in reader.messages():
            topic = connection.topic
            stamps[topic].append(receive_ns)
            if connection.msgtype in NAMED_TYPES and len(stamps[topic]) <= ELEMENT_SAMPLE and topic not in unreadable:
                try:
                    elements(reader.deserialize(data, connection.msgtype), named[topic])
                except (*BAG_ERRORS, KeyError, ValueError):  # inspect lists what it can; the import judges
                    unreadable.add(topic)
        start = reader.start_time
    rows = []
    for topic in sorted(stamps):
        t = (np.array(stamps[topic], dtype=np.int64) - start) / 1e9
        rows.append(
            {
                "topic": topic,
                "type": types[topic],
                "messages": len(t),
                "rate_hz": (len(t) - 1) / (t[-1] - t[0]) if len(t) > 1 and t[-1] > t[0] else np.nan,
                "first_s": t[0] if len(t) else np.nan,
                "last_s": t[-1] if len(t) else np.nan,
                f"pauses_over_{DEFAULT_PAUSE_S:g}_s": int((np.diff(t) > DEFAULT_PAUSE_S).sum()),
                "elements": ", ".join(named[topic]) or unnamed_hint(types[topic], topic in unreadable),
            }
        )
    return pd.DataFrame(rows)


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
                # a time candidate: its rate in samples per unit of the column (per second if it counts seconds)
                "rate_per_unit": (len(v) - 1) / (v[-1] - v[0]) if increasing else np.nan,
            }
        )
    return pd.DataFrame(rows)
