"""The snapshot image set of phase 1: top-down images of the open box with their targets."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from xmodal.core.targets import TARGETS
from xmodal.raw.format import read_image

log = logging.getLogger("xmodal.datasets.snapshots")


def build_snapshot_set(snapshot_dirs: list, label_paths: list, out_path: Path | str) -> dict:
    """Images (n, H, W, 3) uint8 in [0, 255], as the paper feeds them, with their targets."""
    images, ys, objs, files = [], [], [], []
    for shard, lab_path in zip(snapshot_dirs, label_paths):
        labels = pd.read_parquet(lab_path)
        for row in labels.itertuples():
            images.append(read_image(Path(shard) / row.file))
            ys.append([getattr(row, c) for c in TARGETS])
            objs.append(row.object)
            files.append(row.file)
    data = {
        "images": np.stack(images),
        "y": np.array(ys, np.float32),
        "object": np.array(objs),
        "image_file": np.array(files),
        "targets": np.array(TARGETS),
    }
    Path(out_path).parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out_path, **data)
    log.info("%s: %d snapshots", out_path, len(images))
    return data
