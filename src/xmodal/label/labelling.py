"""OpenCV labelling: find the blue object in a top-down frame; position, orientation, shape label."""

from __future__ import annotations

import logging
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from xmodal.core.errors import InputError
from xmodal.ingest.signals import recordings_in, validate_frames_index
from xmodal.raw.format import read_image
from xmodal.raw.metadata import Camera, DatasetMetadata, DatasetObject

log = logging.getLogger("xmodal.label.labelling")
LABEL_COLUMNS = ["x_mm", "y_mm", "theta_deg", "sin2t", "cos2t", "shape_label"]


def object_mask(rgb: np.ndarray, lower, upper) -> np.ndarray:
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    return cv2.inRange(hsv, np.array(lower, np.uint8), np.array(upper, np.uint8))


def label_image(rgb: np.ndarray, obj: DatasetObject, camera: Camera, params: dict) -> dict | None:
    """Label one frame; None when no blob of at least min_area_px is found.

    The blob centroid is back-projected onto the plane through the object's centre (half its
    resting height), which removes the parallax of tall objects. The long edge is the long side of
    the minimum-area rectangle around the back-projected outline; spheres get (0, 0).
    """
    mask = object_mask(rgb, params["hsv_lower"], params["hsv_upper"])
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    blob = max(contours, key=cv2.contourArea)
    area = cv2.contourArea(blob)
    if area < params["min_area_px"]:
        return None
    filled = np.zeros_like(mask)
    cv2.drawContours(filled, [blob], -1, 255, thickness=cv2.FILLED)
    m = cv2.moments(filled & mask, binaryImage=True)
    plane = obj.height_mm / 2
    centre = camera.to_box(np.array([m["m10"] / m["m00"], m["m01"] / m["m00"]]), plane)[0]
    label = {"x_mm": centre[0], "y_mm": centre[1], "area_px": float(m["m00"]), "shape_label": float(obj.shape_label)}
    if obj.is_sphere:
        return {**label, "theta_deg": np.nan, "sin2t": 0.0, "cos2t": 0.0}
    outline = camera.to_box(blob[:, 0, :], plane).astype(np.float32)
    (_, _), (w, h), angle = cv2.minAreaRect(outline)
    theta = (angle if w >= h else angle + 90.0) % 180.0
    return {**label, "theta_deg": theta, "sin2t": np.sin(np.radians(2 * theta)), "cos2t": np.cos(np.radians(2 * theta))}


def _label_files(files: list[Path], obj: DatasetObject, camera: Camera, params: dict) -> tuple[list[dict], list[Path]]:
    rows, missing = [], []
    for path in files:
        label = label_image(read_image(path), obj, camera, params)
        if label is None:
            missing.append(path)
        else:
            rows.append(label)
    return rows, missing


def _fail_on_missing(missing: list[Path]) -> None:
    if missing:
        shown = ", ".join(str(p) for p in missing[:20])
        more = f" and {len(missing) - 20} more" if len(missing) > 20 else ""
        raise InputError(missing[0], f"no object found in {len(missing)} frame(s): {shown}{more}")


def label_frames(
    shard: Path | str, meta: DatasetMetadata, object_id: str, params: dict, out_path: Path | str
) -> pd.DataFrame:
    """Label every camera frame of every recording in a sequence shard."""
    obj = meta.object(object_id, shard)
    camera = meta.camera
    tables, all_missing = [], []
    for rec in recordings_in(shard):
        validate_frames_index(rec)
        index = pd.read_csv(rec / "frames.csv")
        rows, missing = _label_files([rec / f for f in index["file"]], obj, camera, params)
        all_missing += missing
        if not missing:
            table = pd.DataFrame(rows)
            table.insert(0, "time_s", index["time_s"].to_numpy())
            table.insert(0, "file", index["file"].to_numpy())
            table.insert(0, "recording", rec.name)
            tables.append(table)
        log.info("%s: %d frames labelled", rec.name, len(rows))
    _fail_on_missing(all_missing)
    out = pd.concat(tables, ignore_index=True)
    Path(out_path).parent.mkdir(parents=True, exist_ok=True)
    out.to_parquet(out_path, index=False)
    return out


def label_snapshots(
    shard: Path | str, meta: DatasetMetadata, object_id: str, params: dict, out_path: Path | str
) -> pd.DataFrame:
    """Label every snapshot image of a shard."""
    shard = Path(shard)
    obj = meta.object(object_id, shard)
    files = sorted(shard.glob("*.png"))
    if not files:
        raise InputError(shard, "no snapshot images in this folder")
    rows, missing = _label_files(files, obj, meta.camera, params)
    _fail_on_missing(missing)
    out = pd.DataFrame(rows)
    out.insert(0, "file", [f.name for f in files])
    out.insert(0, "object", object_id)
    Path(out_path).parent.mkdir(parents=True, exist_ok=True)
    out.to_parquet(out_path, index=False)
    log.info("%s: %d snapshots labelled", shard, len(out))
    return out
