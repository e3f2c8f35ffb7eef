"""Labelling: OpenCV finds the blue object in a top-down frame (position, orientation, shape label);
a recording without a camera brings a table of the object's pose instead."""

from __future__ import annotations

import logging
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from xmodal.core.errors import InputError
from xmodal.ingest.signals import labelled_by_table, read_label_table, recordings_in, validate_frames_index
from xmodal.raw.format import FRAME_INDEX, LABEL_TABLE, read_image
from xmodal.raw.metadata import Camera, DatasetMetadata, DatasetObject

log = logging.getLogger("xmodal.label.labelling")
LABEL_COLUMNS = ["x_mm", "y_mm", "theta_deg", "sin2t", "cos2t", "shape_label"]
# blob area / footprint: 0.78-1.07 on the twin (perspective, shading); far outside is not this object
AREA_RATIO = (0.5, 1.6)
MAX_GAP_FRAMES = 3  # unlabelled frames in a row that interpolation may bridge (0.3 s at 10 Hz)
MAX_UNLABELLED_SHARE = 0.2  # an occluded or blurred frame now and then; more means a wrong set-up


def object_mask(rgb: np.ndarray, lower, upper) -> np.ndarray:
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    return cv2.inRange(hsv, np.array(lower, np.uint8), np.array(upper, np.uint8))


class UnlabelledFrame(Exception):
    """A frame that yields no trustworthy label; the message says why."""


def label_image(rgb: np.ndarray, obj: DatasetObject, camera: Camera, params: dict) -> dict:
    """Label one frame, or raise UnlabelledFrame with the reason it cannot be labelled.

    The blob centroid is back-projected onto the plane through the object's centre (half its
    resting height), which removes the parallax of tall objects. The long edge is the long side of
    the minimum-area rectangle around the back-projected outline; spheres get (0, 0). A label is only
    given when it is plausible: the frame has the camera's size, exactly one blob has the object's
    colour, it does not touch the image border, and its area fits the object's footprint.
    """
    want = (camera.height_px, camera.width_px, 3)
    if rgb.shape != want:
        raise UnlabelledFrame(f"frame is {rgb.shape[1]}x{rgb.shape[0]} px, the camera is {want[1]}x{want[0]}")
    mask = object_mask(rgb, params["hsv_lower"], params["hsv_upper"])
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    blobs = [c for c in contours if cv2.contourArea(c) >= params["min_area_px"]]
    if not blobs:
        raise UnlabelledFrame("no object found")
    if len(blobs) > 1:
        raise UnlabelledFrame(f"{len(blobs)} blobs of the object's colour, expected one")
    blob = blobs[0]
    x, y, w, h = cv2.boundingRect(blob)
    if x == 0 or y == 0 or x + w == camera.width_px or y + h == camera.height_px:
        raise UnlabelledFrame("the object touches the image border (partly out of view?)")
    filled = np.zeros_like(mask)
    cv2.drawContours(filled, [blob], -1, 255, thickness=cv2.FILLED)
    m = cv2.moments(filled & mask, binaryImage=True)
    ratio = m["m00"] / footprint_px(obj, camera)
    if not AREA_RATIO[0] <= ratio <= AREA_RATIO[1]:
        raise UnlabelledFrame(
            f"blob of {m['m00']:.0f} px is {ratio:.2f} times the object's footprint "
            f"(expected {AREA_RATIO[0]}-{AREA_RATIO[1]})"
        )
    plane = obj.height_mm / 2
    centre = camera.to_box(np.array([m["m10"] / m["m00"], m["m01"] / m["m00"]]), plane)[0]
    label = {"x_mm": centre[0], "y_mm": centre[1], "area_px": float(m["m00"]), "shape_label": float(obj.shape_label)}
    if obj.is_sphere:
        return {**label, "theta_deg": np.nan, "sin2t": 0.0, "cos2t": 0.0}
    outline = camera.to_box(blob[:, 0, :], plane).astype(np.float32)
    (_, _), (w, h), angle = cv2.minAreaRect(outline)
    theta = (angle if w >= h else angle + 90.0) % 180.0
    return {**label, "theta_deg": theta, "sin2t": np.sin(np.radians(2 * theta)), "cos2t": np.cos(np.radians(2 * theta))}


def footprint_px(obj: DatasetObject, camera: Camera) -> float:
    """Area in pixels of the object's outline seen from above, at the height of its top face."""
    size = obj.size_mm
    area_mm2 = np.pi * size[0] ** 2 / 4 if obj.is_sphere else size[0] * size[1]
    return area_mm2 * (camera.focal_px / (camera.height_mm - obj.height_mm)) ** 2


def _label_files(files: list[Path], obj: DatasetObject, camera: Camera, params: dict) -> tuple[list, list, list]:
    """(indices of the labelled files, their labels, (file, reason) of the others)."""
    kept, rows, failed = [], [], []
    for i, path in enumerate(files):
        try:
            rows.append(label_image(read_image(path), obj, camera, params))
            kept.append(i)
        except UnlabelledFrame as reason:
            failed.append((path, str(reason)))
    return kept, rows, failed


def _check_unlabelled(failed: list, total: int) -> None:
    """A few frames without a label are dropped (windows interpolate across them), each named in the log;
    more than MAX_UNLABELLED_SHARE of a recording or shard is an error naming the frames and why."""
    if len(failed) > MAX_UNLABELLED_SHARE * total:
        shown = ", ".join(f"{p} ({reason})" for p, reason in failed[:10])
        more = f" and {len(failed) - 10} more" if len(failed) > 10 else ""
        raise InputError(failed[0][0], f"{len(failed)} of {total} frame(s) cannot be labelled: {shown}{more}")
    for path, reason in failed:
        log.warning("%s: no label (%s); the frame is left out", path, reason)


def _check_gaps(kept: list[int], files: list[str], rec: Path) -> None:
    """Windows interpolate targets between labelled frames and reach one frame period past the ends:
    more than MAX_GAP_FRAMES missing in a row inside, or more than one at either end, leaves windows
    without a trustworthy target."""
    bounds = [-1, *kept, len(files)]
    for before, after in zip(bounds, bounds[1:]):
        missing = after - before - 1
        at_end = before == -1 or after == len(files)
        if missing > (1 if at_end else MAX_GAP_FRAMES):
            raise InputError(
                rec,
                f"frames {files[before + 1]} to {files[after - 1]} ({missing} in a row) have no label: "
                "windows there would have no trustworthy target",
            )


def label_frames(
    shard: Path | str, meta: DatasetMetadata, object_id: str, params: dict, out_path: Path | str
) -> pd.DataFrame:
    """Label every recording in a sequence shard: from its camera frames, or from its label table."""
    obj = meta.object(object_id, shard)
    tables = []
    for rec in recordings_in(shard):
        if labelled_by_table(rec):
            table = table_labels(rec, obj, meta.box_inner_mm)
            log.info("%s: %d labels from %s", rec.name, len(table), LABEL_TABLE)
        else:
            table = camera_labels(rec, obj, meta, params)
            log.info("%s: %d frames labelled", rec.name, len(table))
        tables.append(table)
    out = pd.concat(tables, ignore_index=True)
    Path(out_path).parent.mkdir(parents=True, exist_ok=True)
    out.to_parquet(out_path, index=False)
    return out


def camera_labels(rec: Path, obj: DatasetObject, meta: DatasetMetadata, params: dict) -> pd.DataFrame:
    if meta.camera is None:
        raise InputError(
            rec, f"has camera frames, but dataset.yaml describes no camera to label them with ({meta.path})"
        )
    validate_frames_index(rec)
    index = pd.read_csv(rec / FRAME_INDEX)
    kept, rows, failed = _label_files([rec / f for f in index["file"]], obj, meta.camera, params)
    _check_unlabelled(failed, len(index))
    _check_gaps(kept, list(index["file"]), rec)
    table = pd.DataFrame(rows)
    table.insert(0, "time_s", index["time_s"].to_numpy()[kept])
    table.insert(0, "file", index["file"].to_numpy()[kept])
    table.insert(0, "recording", rec.name)
    return table


def table_labels(rec: Path, obj: DatasetObject, box_inner_mm) -> pd.DataFrame:
    """Labels from the recording's labels.csv (motion capture, or a placement known beforehand): the
    object's pose at each time; the shape is the object's own. Same columns as the camera's labels."""
    table = read_label_table(rec / LABEL_TABLE, obj.is_sphere, box_inner_mm)
    theta = table["theta_deg"].to_numpy(dtype=float) % 180.0
    turn = np.radians(2 * theta)
    return pd.DataFrame(
        {
            "recording": rec.name,
            "file": LABEL_TABLE,
            "time_s": table["time_s"].to_numpy(dtype=float),
            "x_mm": table["x_mm"].to_numpy(dtype=float),
            "y_mm": table["y_mm"].to_numpy(dtype=float),
            "area_px": np.nan,
            "shape_label": float(obj.shape_label),
            "theta_deg": np.nan if obj.is_sphere else theta,
            "sin2t": 0.0 if obj.is_sphere else np.sin(turn),
            "cos2t": 0.0 if obj.is_sphere else np.cos(turn),
        }
    )


def label_snapshots(
    shard: Path | str, meta: DatasetMetadata, object_id: str, params: dict, out_path: Path | str
) -> pd.DataFrame:
    """Label every snapshot image of a shard."""
    shard = Path(shard)
    obj = meta.object(object_id, shard)
    files = sorted(shard.glob("*.png"))
    if not files:
        raise InputError(shard, "no snapshot images in this folder")
    kept, rows, failed = _label_files(files, obj, meta.camera, params)
    _check_unlabelled(failed, len(files))
    out = pd.DataFrame(rows)
    out.insert(0, "file", [files[i].name for i in kept])
    out.insert(0, "object", object_id)
    Path(out_path).parent.mkdir(parents=True, exist_ok=True)
    out.to_parquet(out_path, index=False)
    log.info("%s: %d snapshots labelled", shard, len(out))
    return out
