"""Import CSV logs into the raw format: one CSV file of signals per recording, with a time column, plus
a folder of camera frames indexed by its frames.csv (file + the same time column, same clock)."""

from __future__ import annotations

import functools
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from xmodal.core.errors import InputError
from xmodal.importers.mapping import (
    RIG_OPTIONAL,
    RIG_REQUIRED,
    Feed,
    Rig,
    channel_list,
    check_keys,
    load_yaml,
    parse_centre,
    parse_rig,
    parse_scalar_feeds,
    parse_tool_rotation,
    positive,
    turn_centres,
)
from xmodal.importers.recordings import SequenceEntry, load_recordings
from xmodal.importers.series import Series, select_frames
from xmodal.importers.writer import write_dataset, write_recording
from xmodal.raw.format import read_image

FRAME_INDEX = "frames.csv"


@dataclass(frozen=True)
class CsvMapping:
    path: Path
    rig: Rig
    time_column: str
    time_scale: float  # to seconds: 1e-9 for nanoseconds
    feeds: tuple[Feed, ...]
    column_names: tuple[str, ...] | None = None  # the logs have no header row; these name their columns

    @property
    def channels(self) -> tuple[str, ...]:
        return tuple(c for feed in self.feeds for c in feed.channels)


def parse_time(path: Path, block: object) -> tuple[str, float]:
    if isinstance(block, str):
        block = {"column": block}
    check_keys(path, block, "time", ("column",), ("scale",))
    return str(block["column"]), positive(path, block.get("scale", 1.0), "time.scale")


def parse_quaternion(path: Path, block: object) -> Feed:
    check_keys(path, block, "quaternion", ("columns", "channels"), ("centre_deg", "tool_rotation_deg"))
    columns = block["columns"]
    if not isinstance(columns, list) or len(columns) != 4 or not all(isinstance(c, str) for c in columns):
        raise InputError(path, f"quaternion.columns must name the x, y, z, w columns, got {columns!r}")
    return Feed(
        "quaternion",
        tuple(columns),
        channel_list(path, block["channels"], "quaternion.channels", 3),
        centre_deg=parse_centre(path, block, "quaternion"),
        tool_rotation_deg=parse_tool_rotation(path, block, "quaternion"),
    )


def load_csv_mapping(path: Path | str) -> CsvMapping:
    path = Path(path).resolve()
    raw = check_keys(
        path,
        load_yaml(path),
        "the mapping",
        RIG_REQUIRED + ("time", "columns"),
        RIG_OPTIONAL + ("quaternion", "column_names"),
    )
    feeds = parse_scalar_feeds(path, raw["columns"], "columns", "column")
    if "quaternion" in raw:
        feeds.append(parse_quaternion(path, raw["quaternion"]))
    fed = [(c, "quaternion" if f.kind == "quaternion" else f"columns.{c}") for f in feeds for c in f.channels]
    column, scale = parse_time(path, raw["time"])
    names = raw.get("column_names")
    if names is not None and (
        not isinstance(names, list) or not all(isinstance(n, str) and n for n in names) or len(set(names)) < len(names)
    ):
        raise InputError(path, f"column_names must list distinct column names, got {names!r}")
    return CsvMapping(
        path, parse_rig(path, raw, fed), column, scale, tuple(feeds), None if names is None else tuple(names)
    )


def read_table(
    path: Path, names: tuple[str, ...] | None = None, rows: int | None = None, header: bool = True
) -> pd.DataFrame:
    """A CSV file with a header row, or, given `names`, one without: then every row must hold that
    many fields. rows: read only the first rows; header=False without names: the columns by index."""
    try:
        if names is None:
            return pd.read_csv(path, nrows=rows, header=0 if header else None)
        table = pd.read_csv(path, header=None, nrows=rows)
    except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        raise InputError(path, f"not a readable CSV file ({err})") from err
    if table.shape[1] != len(names):
        raise InputError(path, f"has {table.shape[1]} columns, the mapping's column_names lists {len(names)}")
    return table.set_axis(list(names), axis=1)


def numeric_column(table: pd.DataFrame, name: str, path: Path, purpose: str) -> np.ndarray:
    if name not in table.columns:
        raise InputError(path, f"column '{name}' ({purpose}) is missing; the file has {list(table.columns)}")
    if table.empty:  # pandas reads a header-only file as text columns: say what is wrong instead
        raise InputError(path, f"holds no data rows below its header {list(table.columns)}")
    if pd.api.types.is_bool_dtype(table[name]):  # counted as numbers by pandas: they would become 0/1
        raise InputError(path, f"column '{name}' ({purpose}) holds booleans, not measurements")
    if not pd.api.types.is_numeric_dtype(table[name]):
        raise InputError(path, f"column '{name}' ({purpose}) is not numeric")
    return table[name].to_numpy(dtype=float)


def csv_series(path: Path, mapping: CsvMapping) -> tuple[Series, float]:
    """All channels of one CSV file, times in seconds from its first row (returned as the clock origin)."""
    table = read_table(path, mapping.column_names)
    raw_times = numeric_column(table, mapping.time_column, path, "time") * mapping.time_scale
    if len(raw_times) == 0:
        raise InputError(path, "the file has no rows")
    parts = []
    for feed in mapping.feeds:
        names = feed.source if isinstance(feed.source, tuple) else (feed.source,)
        raw = np.stack(
            [numeric_column(table, n, path, f"channel(s) {', '.join(feed.channels)}") for n in names], axis=1
        )
        try:
            parts.append(feed.finish(raw))
        except ValueError as err:
            raise InputError(path, f"columns {list(names)}: {err}") from err
    origin = float(raw_times[0])
    return Series(
        path,
        f"column '{mapping.time_column}'",
        raw_times - origin,
        np.hstack(parts),
        mapping.channels,
        turn_centres(mapping.feeds),
    ), origin


def csv_frames(folder: Path, mapping: CsvMapping, origin: float) -> Iterator[tuple[float, object]]:
    """(time, loader) per row of <folder>/frames.csv; image paths there are relative to the folder."""
    index_path = folder / FRAME_INDEX
    if not index_path.is_file():
        raise InputError(
            index_path, f"frame index is missing: it lists each frame's 'file' and '{mapping.time_column}'"
        )
    index = read_table(index_path)
    times = numeric_column(index, mapping.time_column, index_path, "frame time") * mapping.time_scale - origin
    if "file" not in index.columns:
        raise InputError(index_path, "column 'file' (frame image, relative to this folder) is missing")
    for name, t in zip(index["file"].astype(str), times):
        yield float(t), functools.partial(read_image, folder / name)


def import_csv_recording(entry: SequenceEntry, directory: Path, mapping: CsvMapping) -> None:
    series, origin = csv_series(entry.path, mapping)
    write_recording(
        entry,
        directory,
        [series],
        mapping.rig,
        entry.path,
        origin,  # label tables count on the log's clock, scaled like its time column
        lambda start, end: select_frames(
            csv_frames(entry.frames, mapping, origin), (start, end), mapping.rig, entry.frames / FRAME_INDEX, "frames"
        ),
    )


def import_csv(mapping_path: Path | str, recordings_path: Path | str, out: Path | str) -> dict:
    """Convert every CSV recording listed in the recordings file into the raw dataset `out` (all or nothing)."""
    mapping = load_csv_mapping(mapping_path)
    recordings = load_recordings(recordings_path, csv_frames=True)
    return write_dataset(
        out, mapping.path, mapping.rig, recordings, "csv", lambda e, d: import_csv_recording(e, d, mapping)
    )
