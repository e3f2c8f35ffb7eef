"""The raw-recording layout shared by the simulated twin and real robots (see docs/raw-format.md).

<root>/dataset.yaml                                    metadata: rate, channels, objects, camera
<root>/sequences/<split>/<object>/<recording>/signals.parquet   time_s + the 30 channels
<root>/sequences/<split>/<object>/<recording>/frames.csv        frame file, time_s
<root>/sequences/<split>/<object>/<recording>/frames/*.png      top-down RGB frames (labelling only)
<root>/sequences/<split>/<object>/<recording>/labels.csv        instead of frames: time_s, x_mm, y_mm, theta_deg
<root>/sequences/<split>/<object>/<recording>/truth.parquet     optional: simulator truth
<root>/snapshots/<split>/<object>/<recording>.png               still images of the open box
<root>/snapshots/<split>/<object>/truth.csv                     optional: simulator truth
"""

from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import yaml

from xmodal.core.channels import CHANNELS
from xmodal.core.errors import DiskFullError, InputError, is_disk_full, writing

FORMAT_VERSION = 1
FRAME_INDEX = "frames.csv"  # a recording is labelled from its camera frames ...
LABEL_TABLE = "labels.csv"  # ... or from a table of the object's pose (no camera)
LABEL_TABLE_COLUMNS = ("time_s", "x_mm", "y_mm", "theta_deg")
SPLITS = ("train", "test", "untrained")


def sequence_shard(root: Path | str, split: str, object_id: str) -> Path:
    return Path(root) / "sequences" / split / object_id


def snapshot_shard(root: Path | str, split: str, object_id: str) -> Path:
    return Path(root) / "snapshots" / split / object_id


def recording_id(split: str, object_id: str, index: int) -> str:
    return f"{split}-{object_id}-{index:03d}"


@contextmanager
def atomic_directory(final: Path | str):
    """Yield a scratch directory that replaces `final` only if the block succeeds: no partial output."""
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix=f".{final.name}.", dir=final.parent))
    umask = os.umask(0)
    os.umask(umask)
    scratch.chmod(0o777 & ~umask)  # mkdtemp makes it private; the result is shared like any folder
    try:
        yield scratch
        if final.exists():
            shutil.rmtree(final)
        os.replace(scratch, final)
    except OSError as err:
        if is_disk_full(err):  # named by the folder asked for: the scratch folder is gone when anyone reads it
            raise DiskFullError.from_staged(err, [scratch], [final]) from err
        raise
    finally:
        if scratch.exists():
            shutil.rmtree(scratch)


def write_image(path: Path, rgb: np.ndarray) -> None:
    # encoded here and written by Python, not by cv2.imwrite, whose failure (a full disk) has no errno
    encoded, image = cv2.imencode(Path(path).suffix, cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    if not encoded:
        raise OSError(f"cannot encode {path} as {Path(path).suffix}")
    with writing(path):
        Path(path).write_bytes(image.tobytes())


def read_image(path: Path | str) -> np.ndarray:
    """RGB uint8 image; a missing or unreadable file is an InputError naming it."""
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise InputError(path, "frame is missing or not a readable image")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def write_sequence(
    directory: Path, signals: pd.DataFrame, frames: list, truth: pd.DataFrame | None, labels: pd.DataFrame | None = None
) -> None:
    """One recording folder: signals, and either camera frames or a label table (LABEL_TABLE_COLUMNS)."""
    directory.mkdir(parents=True)
    with writing(directory / "signals.parquet"):
        signals.to_parquet(directory / "signals.parquet", index=False)
    if labels is not None:
        with writing(directory / LABEL_TABLE):
            labels[list(LABEL_TABLE_COLUMNS)].to_csv(directory / LABEL_TABLE, index=False)
        return
    (directory / "frames").mkdir()
    rows = []
    for k, (time_s, image) in enumerate(frames):
        name = f"frames/{k:04d}.png"
        write_image(directory / name, image)
        rows.append({"file": name, "time_s": time_s})
    with writing(directory / FRAME_INDEX):
        pd.DataFrame(rows).to_csv(directory / FRAME_INDEX, index=False)
    if truth is not None:
        with writing(directory / "truth.parquet"):
            truth.to_parquet(directory / "truth.parquet", index=False)


def dataset_metadata(
    name: str,
    source: str,
    rate_hz: float,
    frame_rate_hz: float | None,
    objects: list[dict],
    shape_classes: dict,
    box_inner_mm: list,
    camera: dict | None,
    channels: list[dict] = CHANNELS,
) -> dict:
    """dataset.yaml of any source: the twin (all 30 channels), an importer, a lab's own converter."""
    return {
        "format_version": FORMAT_VERSION,
        "name": name,
        "source": source,
        "rate_hz": rate_hz,
        "frame_rate_hz": frame_rate_hz,
        "channels": channels,
        "shape_classes": shape_classes,
        "objects": objects,
        "box": {"inner_mm": list(box_inner_mm)},
        "camera": camera,
    }


def write_metadata(path: Path | str, metadata: dict) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with writing(path):
        Path(path).write_text(yaml.safe_dump(metadata, sort_keys=False))
