"""The dataset metadata (dataset.yaml) as one typed object, read and checked once per job.

Every stage takes a `DatasetMetadata` instead of picking the YAML mapping apart again: the rates,
the channels, the box, the camera with both directions (pixels <-> box), the objects with lookups
by id, and the shape classes.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import jsonschema
import numpy as np
import yaml

from xmodal.core.channels import KNOWN, TIME_COLUMN
from xmodal.core.errors import InputError, check_finite
from xmodal.core.targets import shape_names
from xmodal.core.yamlfile import read_yaml
from xmodal.raw.format import FORMAT_VERSION
from xmodal.raw.objects import resting_height_mm

METADATA_KEYS = (
    "format_version",
    "name",
    "rate_hz",
    "channels",
    "objects",
    "shape_classes",
    "camera",
    "box",
)
CAMERA_FIELDS = ("width_px", "height_px", "fovy_deg", "height_mm")


@dataclass(frozen=True)
class Camera:
    """Pinhole camera above the inner floor centre, looking down; image columns +x, image rows -y."""

    width_px: int
    height_px: int
    fovy_deg: float
    height_mm: float

    @property
    def focal_px(self) -> float:
        return (self.height_px / 2) / np.tan(np.radians(self.fovy_deg) / 2)

    def to_box(self, uv: np.ndarray, plane_mm: float) -> np.ndarray:
        """Back-project pixel coordinates (n, 2) (column, row; pixel centres at integers) onto z=plane."""
        uv = np.atleast_2d(uv).astype(float)
        depth = self.height_mm - plane_mm
        x = (uv[:, 0] - (self.width_px - 1) / 2) / self.focal_px * depth
        y = -(uv[:, 1] - (self.height_px - 1) / 2) / self.focal_px * depth
        return np.stack([x, y], axis=1)

    def to_pixels(self, xy_mm: np.ndarray, plane_mm: float) -> np.ndarray:
        """Box-frame (..., 2) points on the plane z = plane_mm to image (column, row)."""
        depth = self.height_mm - plane_mm
        u = xy_mm[..., 0] / depth * self.focal_px + (self.width_px - 1) / 2
        v = -xy_mm[..., 1] / depth * self.focal_px + (self.height_px - 1) / 2
        return np.stack([u, v], axis=-1)


@dataclass(frozen=True)
class Channel:
    name: str
    unit: str
    group: str
    raw_unit: bool = False  # one of the 30 channels in the sensor's own unit, declared by the lab (raw-format.md)


@dataclass(frozen=True)
class DatasetObject:
    """What a dataset records of each object: enough to label its frames and score predictions."""

    id: str
    geometry: str | None  # None: not given (a dataset without a camera; not a sphere)
    size_mm: tuple[float, ...] | None
    shape_label: float

    @property
    def is_sphere(self) -> bool:
        return self.geometry == "sphere"

    @property
    def height_mm(self) -> float:
        return resting_height_mm(self.geometry, self.size_mm)


@dataclass(frozen=True)
class DatasetMetadata:
    path: Path
    name: str
    source: str | None
    rate_hz: float
    frame_rate_hz: float | None  # the camera's; None without a camera
    channels: tuple[Channel, ...]
    objects: tuple[DatasetObject, ...]
    shape_classes: dict[str, float]
    camera: Camera | None  # None: the dataset has no camera (labels from tables, no snapshots)
    box_inner_mm: tuple[float, float, float]

    @property
    def channel_names(self) -> list[str]:
        return [c.name for c in self.channels]

    @property
    def label_period_s(self) -> float:
        """How far outside its labels a target may be read: one camera frame; without a camera, one
        sample (a label table must cover its recording, docs/raw-format.md)."""
        return 1.0 / (self.frame_rate_hz or self.rate_hz)

    @property
    def channel_groups(self) -> list[tuple[str, str]]:
        """(name, group) of each channel, for select_channels."""
        return [(c.name, c.group) for c in self.channels]

    @property
    def object_ids(self) -> list[str]:
        return [o.id for o in self.objects]

    def object(self, object_id: str, where: Path | str | None = None) -> DatasetObject:
        """The object with this id; an InputError naming `where` (or dataset.yaml) when it is not listed."""
        for obj in self.objects:
            if obj.id == object_id:
                return obj
        raise InputError(where or self.path, f"object {object_id!r} is not listed in the dataset metadata")

    def is_sphere(self, object_ids) -> np.ndarray:
        """Per id: True for spheres, which have no orientation."""
        spheres = {o.id: o.is_sphere for o in self.objects}
        return np.array([spheres[str(i)] for i in object_ids], dtype=bool)

    @property
    def shape_values(self) -> list[float]:
        """Shape label values in the order dataset.yaml lists the classes."""
        return list(self.shape_classes.values())

    @property
    def label_values(self) -> list[float]:
        return sorted(self.shape_classes.values())

    @property
    def shape_names(self) -> list[str]:
        return shape_names(self.shape_classes)


ALL_CHANNELS = "all"


def select_channels(channels: Iterable[tuple[str, str]], wanted: str | list[str], where: str) -> list[str]:
    """The channels a model reads, in the dataset's order: `wanted` is 'all' or a list of channel and
    group names. `channels` holds the dataset's (name, group) pairs; a name it lacks fails, naming `where`."""
    channels = list(channels)
    if wanted == ALL_CHANNELS:
        return [name for name, _ in channels]
    names = {name for name, _ in channels}
    groups = {group for _, group in channels}
    unknown = [w for w in wanted if w not in names and w not in groups]
    if unknown:
        raise InputError(
            where,
            f"{unknown} are neither channels nor channel groups of the dataset "
            f"(groups {sorted(groups)}; channels {[name for name, _ in channels]})",
        )
    return [name for name, group in channels if name in wanted or group in wanted]


@functools.cache
def _validator() -> jsonschema.Draft202012Validator:
    schema = yaml.safe_load(resources.files(__package__).joinpath("dataset.schema.yaml").read_text())
    return jsonschema.Draft202012Validator(schema)


def _check(path: Path, meta: object) -> dict:
    """dataset.yaml against its schema; the first problem is an InputError naming the key."""
    if not isinstance(meta, dict):
        raise InputError(path, "dataset metadata must be a mapping")
    for key in METADATA_KEYS:  # the most common problem, in the words the docs use
        if key not in meta:
            raise InputError(path, f"metadata lacks the key '{key}'")
    if meta["format_version"] != FORMAT_VERSION:
        raise InputError(path, f"format_version {meta['format_version']!r} is not {FORMAT_VERSION}")
    error = jsonschema.exceptions.best_match(_validator().iter_errors(meta))
    if error is not None:
        where = ".".join(str(p) for p in error.absolute_path) or "dataset.yaml"
        raise InputError(path, f"{where}: {error.message}")
    check_finite(meta, path)
    if meta["camera"] is not None:
        if meta.get("frame_rate_hz") is None:
            raise InputError(path, "frame_rate_hz: the camera's frame rate is required where a camera is described")
        for i, obj in enumerate(meta["objects"] or []):  # the labeller back-projects outlines from their size
            if obj.get("geometry") is None or obj.get("size_mm") is None:
                raise InputError(path, f"objects.{i} ({obj['id']}): geometry and size_mm are required with a camera")
    check_channels(path, meta["channels"])
    return meta


def check_channels(path: Path, channels: list[dict]) -> None:
    """Any subset of the 30 known channels, with their units and groups, plus channels of the dataset's own;
    each name once (they become the columns of signals.parquet)."""
    seen = set()
    for channel in channels:
        name = channel["name"]
        if name in seen or name == TIME_COLUMN:
            raise InputError(path, f"channels: {name!r} is listed twice or is the time column")
        seen.add(name)
        known = KNOWN.get(name)
        if known is None:
            if channel.get("raw_unit"):
                raise InputError(
                    path, f"channel '{name}': raw_unit applies to the 30 channels only; its unit is its own"
                )
            continue
        if channel["group"] != known["group"]:
            raise InputError(path, f"channel '{name}' has group {channel['group']!r}, expected {known['group']!r}")
        if channel["unit"] != known["unit"] and not channel.get("raw_unit"):
            raise InputError(
                path,
                f"channel '{name}' has unit {channel['unit']!r}, expected {known['unit']!r} (a sensor that "
                "reports raw values, such as ADC counts, marks the channel raw_unit: true)",
            )


def read_metadata(path: Path | str) -> DatasetMetadata:
    """Parse and check dataset.yaml; malformed metadata is an InputError naming the key."""
    return parse_metadata(read_yaml(path, "dataset metadata"), path)


def parse_metadata(raw: object, path: Path | str = "dataset.yaml") -> DatasetMetadata:
    """The typed metadata of an already parsed dataset.yaml mapping (errors name `path`)."""
    path = Path(path)
    meta = _check(path, raw)
    cam = meta["camera"]
    return DatasetMetadata(
        path=path,
        name=meta["name"],
        source=meta.get("source"),
        rate_hz=meta["rate_hz"],
        frame_rate_hz=meta.get("frame_rate_hz"),
        channels=tuple(Channel(c["name"], c["unit"], c["group"], bool(c.get("raw_unit"))) for c in meta["channels"]),
        objects=tuple(
            DatasetObject(
                str(o["id"]),
                o.get("geometry"),
                None if o.get("size_mm") is None else tuple(o["size_mm"]),
                o["shape_label"],
            )
            for o in meta["objects"] or []
        ),
        shape_classes=dict(meta["shape_classes"]),
        camera=None if cam is None else Camera(*(cam[f] for f in CAMERA_FIELDS)),
        box_inner_mm=tuple(meta["box"]["inner_mm"]),
    )
