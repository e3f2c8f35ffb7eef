"""The mapping file's shared blocks: strict YAML, key checks, the rig (rates, camera, box) and channel feeds."""

from __future__ import annotations

from collections.abc import Hashable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from scipy.spatial.transform import Rotation

from xmodal.core.channels import CHANNEL_NAMES
from xmodal.core.errors import InputError
from xmodal.core.yamlfile import LimitedLoader, read_yaml

CAMERA_KEYS = ("model", "width_px", "height_px", "fovy_deg", "height_mm")
DEFAULT_MAX_GAP_S = 0.1  # a sensor silent for longer than this would be interpolated across: refuse it


# --- YAML and key checks ---------------------------------------------------------------------


class _StrictLoader(LimitedLoader):
    """SafeLoader that refuses duplicate keys: a channel listed twice must not silently win."""


def _mapping_without_duplicates(loader: _StrictLoader, node: yaml.MappingNode) -> dict:
    loader.flatten_mapping(node)
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node)
        if not isinstance(key, Hashable):  # construct_mapping reports those itself
            continue
        if key in seen:
            raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=True)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_duplicates)


def load_yaml(path: Path) -> dict:
    raw = read_yaml(path, "YAML file", _StrictLoader)
    if not isinstance(raw, dict):
        raise InputError(path, "must be a YAML mapping")
    return raw


def check_keys(
    path: Path, block: object, context: str, required: Iterable[str] = (), optional: Iterable[str] = ()
) -> dict:
    """`block` must be a mapping with all `required` keys and nothing beyond `optional`: typos fail loudly."""
    required, optional = tuple(required), tuple(optional)
    if not isinstance(block, dict):
        raise InputError(path, f"{context} must be a mapping, got {block!r}")
    missing = [k for k in required if k not in block]
    if missing:
        raise InputError(path, f"{context} lacks the key(s) {missing}")
    unknown = sorted(str(k) for k in set(block) - set(required) - set(optional))
    if unknown:
        raise InputError(path, f"{context} has unknown key(s) {unknown}; allowed: {sorted(required + optional)}")
    return block


def positive(path: Path, value: object, context: str) -> float:
    """The value itself (an int stays an int in dataset.yaml), once checked."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
        raise InputError(path, f"{context} must be a positive number, got {value!r}")
    return value


def number(path: Path, value: object, context: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(path, f"{context} must be a number, got {value!r}")
    return float(value)


# --- the rig block of a mapping file ---------------------------------------------------------


@dataclass(frozen=True)
class Rig:
    """Output rates, camera and box: what every recording of one rig shares."""

    rate_hz: float
    frame_rate_hz: float
    camera: dict
    box: dict
    max_gap_s: float


RIG_REQUIRED = ("rate_hz", "frame_rate_hz", "camera", "box")
RIG_OPTIONAL = ("max_gap_s",)


def parse_rig(path: Path, raw: dict) -> Rig:
    camera = check_keys(path, raw["camera"], "camera", CAMERA_KEYS)
    if camera["model"] != "pinhole":
        raise InputError(path, f"camera.model must be 'pinhole', got {camera['model']!r}")
    for key in CAMERA_KEYS[1:]:
        positive(path, camera[key], f"camera.{key}")
    box = check_keys(path, raw["box"], "box", ("inner_mm",))
    inner = box["inner_mm"]
    if not isinstance(inner, list) or len(inner) != 3:
        raise InputError(path, f"box.inner_mm must be [x, y, z], got {inner!r}")
    for value in inner:
        positive(path, value, "box.inner_mm")
    return Rig(
        rate_hz=positive(path, raw["rate_hz"], "rate_hz"),
        frame_rate_hz=positive(path, raw["frame_rate_hz"], "frame_rate_hz"),
        camera=dict(camera),
        box={"inner_mm": list(inner)},
        max_gap_s=positive(path, raw.get("max_gap_s", DEFAULT_MAX_GAP_S), "max_gap_s"),
    )


# --- channel feeds ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Feed:
    """One source of channels: a scalar field, an array (element-wise) or a quaternion (-> yaw, pitch, roll).

    `source` is a message field path (ROS) or a column name / list of columns (CSV).
    """

    kind: str  # "scalar", "array" or "quaternion"
    source: str | tuple[str, ...]
    channels: tuple[str, ...]
    scale: float = 1.0
    offset: float = 0.0
    centre_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)  # quaternion only: see quaternion_to_ypr

    def finish(self, raw: np.ndarray) -> np.ndarray:
        """(n, k) raw values -> (n, len(channels)) channel values in the channels' units."""
        if self.kind == "quaternion":
            return quaternion_to_ypr(raw, self.centre_deg)
        return raw * self.scale + self.offset


def parse_centre(path: Path, spec: dict, context: str) -> tuple[float, float, float]:
    """Optional `centre_deg: [yaw, pitch, roll]` of a quaternion feed (default 0, 0, 0)."""
    centre = spec.get("centre_deg", [0.0, 0.0, 0.0])
    if not isinstance(centre, list) or len(centre) != 3:
        raise InputError(path, f"{context}.centre_deg must be [yaw, pitch, roll] in degrees, got {centre!r}")
    return tuple(number(path, c, f"{context}.centre_deg") for c in centre)


def parse_scalar_feeds(path: Path, block: object, context: str, key: str) -> list[Feed]:
    """`channel: name` or `channel: {<key>: name, scale: s, offset: o}`; value = raw * scale + offset."""
    if not isinstance(block, dict):
        raise InputError(path, f"{context} must map channel names to {key}s, got {block!r}")
    feeds = []
    for channel, spec in block.items():  # unknown channel names fail in check_coverage
        where = f"{context}.{channel}"
        if isinstance(spec, str):
            spec = {key: spec}
        spec = check_keys(path, spec, where, (key,), ("scale", "offset"))
        if not isinstance(spec[key], str) or not spec[key]:
            raise InputError(path, f"{where}.{key} must be a name, got {spec[key]!r}")
        feeds.append(
            Feed(
                "scalar",
                spec[key],
                (str(channel),),
                number(path, spec.get("scale", 1.0), f"{where}.scale"),
                number(path, spec.get("offset", 0.0), f"{where}.offset"),
            )
        )
    return feeds


def channel_list(path: Path, value: object, context: str, length: int | None = None) -> tuple[str, ...]:
    if not isinstance(value, list) or not value or not all(isinstance(c, str) for c in value):
        raise InputError(path, f"{context} must be a list of channel names, got {value!r}")
    if length is not None and len(value) != length:
        raise InputError(path, f"{context} must list {length} channels, got {len(value)}")
    return tuple(value)


def check_coverage(path: Path, feeds: list[tuple[str, str]]) -> None:
    """Every one of the 30 channels fed exactly once; `feeds` holds (channel, where it comes from)."""
    fed: dict[str, str] = {}
    for channel, source in feeds:
        if channel not in CHANNEL_NAMES:
            raise InputError(path, f"'{channel}' (in {source}) is not one of the 30 channels {CHANNEL_NAMES}")
        if channel in fed:
            raise InputError(path, f"channel '{channel}' is fed twice: by {fed[channel]} and by {source}")
        fed[channel] = source
    missing = [c for c in CHANNEL_NAMES if c not in fed]
    if missing:
        raise InputError(
            path, f"channel(s) {missing} are not fed by the mapping; every channel needs exactly one source"
        )


def quaternion_to_ypr(quat_xyzw: np.ndarray, centre_deg=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(n, 4) x, y, z, w -> (n, 3) intrinsic ZYX yaw, pitch, roll in degrees, unwrapped over time.

    Unwrapping keeps an angle continuous where it crosses ±180° (a gripper pointing down sits at
    roll ≈ 180°): interpolation and min-max scaling would otherwise see a 360° jump. Each recording
    is then shifted by whole turns so that its median lies within ±180° of `centre_deg`: the same
    pose gets the same number in every recording, whichever side of ±180° the recording starts on.
    """
    norms = np.linalg.norm(quat_xyzw, axis=1)
    if not (norms > 1e-9).all():
        raise ValueError(f"zero quaternion at sample {int(np.argmin(norms))}")
    ypr = np.unwrap(Rotation.from_quat(quat_xyzw).as_euler("ZYX", degrees=True), period=360.0, axis=0)
    turns = np.round((np.median(ypr, axis=0) - np.asarray(centre_deg, dtype=float)) / 360.0)
    return ypr - 360.0 * turns
