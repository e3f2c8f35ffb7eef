"""Ingestion: validate raw recordings, resample them to the model rate, fit the scalers."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from xmodal.core.channels import TIME_COLUMN
from xmodal.core.errors import InputError
from xmodal.core.names import inside
from xmodal.raw.format import FRAME_INDEX, LABEL_TABLE, LABEL_TABLE_COLUMNS
from xmodal.raw.metadata import DatasetMetadata

log = logging.getLogger("xmodal.ingest.signals")
RATE_TOLERANCE = 0.05  # measured rate may differ from the declared one by 5 %
FLOAT_EXACT_INTEGER = 2**53  # integer samples beyond this are sentinels, not readings
MAX_GAP_PERIODS = 3  # a pause longer than 3 sample periods is a gap, not jitter
SHARD_COLUMNS = ("recording", "source", "step")  # what an ingested table holds beside time_s and the channels


def read_signals(path: Path, channels: list[str]) -> pd.DataFrame:
    """time_s and `channels` of a signals.parquet, as floats; further columns are left out."""
    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowException) as err:
        raise InputError(path, f"not a readable Parquet file ({err})") from err
    frame = table.to_pandas()
    columns = [TIME_COLUMN, *channels]
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise InputError(path, f"missing channel column(s) {missing} (dataset.yaml lists them)")
    for col in columns:
        values = frame[col]
        if pd.api.types.is_bool_dtype(values):  # pandas counts booleans as numbers: they would become 0/1
            raise InputError(path, f"column '{col}' holds booleans, not measurements: write the sensor's values")
        if not pd.api.types.is_numeric_dtype(values):
            raise InputError(path, f"column '{col}' is not numeric")
        if pd.api.types.is_integer_dtype(values) and len(values):
            beyond = np.abs(values.to_numpy().astype(float)) > FLOAT_EXACT_INTEGER
            if beyond.any():  # an int64 sentinel would squash the channel's scaling to a constant
                row = int(np.argmax(beyond))
                raise InputError(
                    path,
                    f"column '{col}' holds {values.iloc[row]} at row {row}, beyond the integers a float64 holds "
                    "exactly (2^53): a placeholder for a missing value? Remove those samples from the recording",
                )
    return frame[columns].astype(float)


def validate_signals(path: Path, frame: pd.DataFrame, rate_hz: float) -> None:
    values = frame.to_numpy()
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise InputError(path, f"{bad.sum()} NaN/inf value(s), first in '{frame.columns[col]}' at row {row}")
    time = frame[TIME_COLUMN].to_numpy()
    if len(time) < 2:
        raise InputError(path, f"only {len(time)} sample(s)")
    dt = np.diff(time)
    if (dt <= 0).any():
        i = int(np.argmax(dt <= 0))
        raise InputError(
            path, f"timestamps are not strictly increasing at row {i + 1} (t={time[i + 1]:.4f} s after {time[i]:.4f} s)"
        )
    measured = 1.0 / float(np.median(dt))
    if abs(measured - rate_hz) > RATE_TOLERANCE * rate_hz:
        raise InputError(path, f"sampling rate {measured:.2f} Hz does not match the declared {rate_hz} Hz")
    if dt.max() > MAX_GAP_PERIODS / rate_hz:
        i = int(np.argmax(dt))
        raise InputError(path, f"gap of {dt[i]:.3f} s in the timestamps at t={time[i]:.3f} s")


def resample(frame: pd.DataFrame, rate_hz: float) -> pd.DataFrame:
    """Linear interpolation onto a uniform grid at rate_hz from the first sample, on the recording's
    own clock (the one frames.csv uses, so labels and signals stay aligned)."""
    time = frame[TIME_COLUMN].to_numpy()
    rel = time - time[0]
    grid = np.arange(int(np.floor(rel[-1] * rate_hz + 1e-6)) + 1) / rate_hz
    out = {TIME_COLUMN: time[0] + grid}
    for col in frame.columns.drop(TIME_COLUMN):
        out[col] = np.interp(grid, rel, frame[col].to_numpy())
    return pd.DataFrame(out)


def labelled_by_table(rec: Path) -> bool:
    """Whether a recording is labelled by its label table (True) or its camera frames (False); it must
    hold exactly one of the two."""
    for name in (LABEL_TABLE, FRAME_INDEX):
        if (rec / name).is_dir():
            raise InputError(rec / name, "is a folder where a file belongs")
    table, frames = (rec / LABEL_TABLE).is_file(), (rec / FRAME_INDEX).is_file()
    if table == frames:
        what = "both" if table else "neither"
        raise InputError(rec, f"holds {what} {FRAME_INDEX} (camera frames) and {LABEL_TABLE} (a label table): give one")
    return table


def read_label_table(path: Path, is_sphere: bool, box_inner_mm=None) -> pd.DataFrame:
    """A recording's labels.csv, checked: numeric, finite, time strictly increasing, at least two rows
    (a pose known for the whole recording is its first and last time); a sphere's theta_deg may be empty or absent.
    With the box's inner size, also physical: every position on the box's inner floor, and no faster
    motion between two rows than MAX_LABEL_SPEED_MM_S (the checks a camera's labels pass by construction)."""
    try:
        table = pd.read_csv(path)
    except (OSError, UnicodeDecodeError, ValueError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        raise InputError(path, f"cannot read the label table ({err})") from err
    if is_sphere and "theta_deg" not in table.columns:  # a sphere has no orientation
        table["theta_deg"] = np.nan
    missing = [c for c in LABEL_TABLE_COLUMNS if c not in table.columns]
    if missing:
        raise InputError(path, f"label table lacks the column(s) {missing}; it needs {list(LABEL_TABLE_COLUMNS)}")
    if len(table) < 2:
        raise InputError(path, f"{len(table)} row(s): a label table needs at least the recording's first and last time")
    needed = ["time_s", "x_mm", "y_mm"] + ([] if is_sphere else ["theta_deg"])
    for col in LABEL_TABLE_COLUMNS:
        values = pd.to_numeric(table[col], errors="coerce")
        if (values.isna() & table[col].notna()).any() or pd.api.types.is_bool_dtype(table[col]):
            raise InputError(path, f"column '{col}' is not numeric")
        if col in needed and not np.isfinite(values.to_numpy(dtype=float)).all():
            row = int(np.argmin(np.isfinite(values.to_numpy(dtype=float))))
            raise InputError(path, f"column '{col}' holds an empty, NaN or infinite value at row {row}")
        table[col] = values
    if (np.diff(table["time_s"].to_numpy()) <= 0).any():
        raise InputError(path, "label times are not strictly increasing")
    if box_inner_mm is not None:
        _check_label_plausibility(path, table, box_inner_mm)
    return table


MAX_LABEL_SPEED_MM_S = 2000.0  # an object tumbling inside a swung box moves about 1 m/s at most


def _check_label_plausibility(path: Path, table: pd.DataFrame, box_inner_mm) -> None:
    xy = table[["x_mm", "y_mm"]].to_numpy(dtype=float)
    half = np.asarray(box_inner_mm[:2], dtype=float) / 2
    outside = (np.abs(xy) > half).any(axis=1)
    if outside.any():
        row = int(np.argmax(outside))
        raise InputError(
            path,
            f"row {row} puts the object at ({xy[row, 0]:g}, {xy[row, 1]:g}) mm, outside the box's inner floor "
            f"(x within ±{half[0]:g}, y within ±{half[1]:g} mm of its centre; dataset.yaml box.inner_mm)",
        )
    speed = np.linalg.norm(np.diff(xy, axis=0), axis=1) / np.diff(table["time_s"].to_numpy(dtype=float))
    if (speed > MAX_LABEL_SPEED_MM_S).any():
        row = int(np.argmax(speed > MAX_LABEL_SPEED_MM_S))
        raise InputError(
            path,
            f"the object moves {speed[row]:.0f} mm/s between rows {row} and {row + 1}, faster than "
            f"{MAX_LABEL_SPEED_MM_S:g} mm/s: times in another unit (ms?) or positions in another (m?)",
        )


def validate_frames_index(rec_dir: Path) -> None:
    index_path = rec_dir / FRAME_INDEX
    try:
        index = pd.read_csv(index_path)
    except (OSError, UnicodeDecodeError, ValueError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        raise InputError(index_path, f"cannot read the frame index ({err})") from err
    if not {"file", "time_s"} <= set(index.columns) or index.empty:
        raise InputError(index_path, "needs columns 'file' and 'time_s' and at least one frame")
    times = index["time_s"]
    if not pd.api.types.is_numeric_dtype(times) or pd.api.types.is_bool_dtype(times):
        raise InputError(index_path, "column 'time_s' is not numeric")
    if not np.isfinite(times.to_numpy(dtype=float)).all():
        raise InputError(index_path, "column 'time_s' holds NaN or infinite times")
    if (np.diff(times.to_numpy()) <= 0).any():
        raise InputError(index_path, "frame timestamps are not strictly increasing")
    for name in index["file"]:
        if not isinstance(name, str) or Path(name).is_absolute():
            raise InputError(index_path, f"frame file {name!r} must be a path relative to the recording")
        frame = inside(rec_dir, rec_dir / name, index_path)  # a frames table names files of its own recording
        if not frame.is_file():
            raise InputError(frame, "frame listed in frames.csv does not exist")


def recordings_in(shard: Path | str) -> list[Path]:
    shard = Path(shard)
    entries = sorted(p for p in shard.iterdir() if not p.name.startswith(".")) if shard.is_dir() else []
    for entry in entries:  # never skip a recording silently: a file, a dangling link or a link loop is an error
        try:
            is_folder = entry.is_dir() and entry.resolve(strict=True).is_dir()
        except (OSError, RuntimeError) as err:
            raise InputError(entry, f"cannot be read as a recording folder ({err})") from err
        if not is_folder:
            raise InputError(entry, "is not a recording folder (a shard holds one folder per recording)")
    recs = entries
    if not recs:
        raise InputError(shard, "no recordings in this folder")
    return recs


def ingest_shard(
    shard: Path | str, meta: DatasetMetadata, out_path: Path | str, rate_hz: float, expected: int | None = None
) -> pd.DataFrame:
    """Validate every recording of a shard and write them, resampled, as one long Parquet table.

    `expected`, when known (the twin's config says how many it records), must be the number of
    recordings found. Whether a recording holds at least one window is checked where windows are
    cut: the window length is an experiment parameter, and changing it must not re-run ingestion.
    """
    recordings = recordings_in(shard)
    if expected is not None and len(recordings) != expected:
        raise InputError(shard, f"holds {len(recordings)} recording(s), the configuration records {expected}")
    parts = []
    for rec in recordings:
        signals_path = rec / "signals.parquet"
        if signals_path.is_dir():
            raise InputError(signals_path, "is a folder where the recording's signals file belongs")
        if not signals_path.is_file():
            raise InputError(signals_path, "signals file is missing")
        frame = read_signals(signals_path, meta.channel_names)
        validate_signals(signals_path, frame, float(meta.rate_hz))
        out = resample(frame, rate_hz)
        if labelled_by_table(rec):  # the labelling stage reads the table; the camera's index is checked here
            read_label_table(rec / LABEL_TABLE, meta.object(Path(shard).name, shard).is_sphere, meta.box_inner_mm)
        else:
            validate_frames_index(rec)
        out.insert(0, "step", np.arange(len(out)))  # SHARD_COLUMNS, in that order
        out.insert(0, "source", str(signals_path))
        out.insert(0, "recording", rec.name)
        parts.append(out)
        log.info("%s: %d samples -> %d steps at %g Hz", rec.name, len(frame), len(out), rate_hz)
    table = pd.concat(parts, ignore_index=True)
    Path(out_path).parent.mkdir(parents=True, exist_ok=True)
    table.to_parquet(out_path, index=False)
    return table
