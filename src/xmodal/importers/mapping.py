"""The mapping file's shared blocks: strict YAML, key checks, the rig (rates, camera, box) and channel feeds."""

from __future__ import annotations

import re
from collections.abc import Hashable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from scipy.spatial.transform import Rotation

from xmodal.core.channels import CHANNEL_NAMES, CHANNELS, KNOWN, TIME_COLUMN
from xmodal.core.errors import InputError
from xmodal.core.yamlfile import LimitedLoader, read_yaml

CAMERA_KEYS = ("model", "width_px", "height_px", "fovy_deg", "height_mm")
NAME = r"[A-Za-z][A-Za-z0-9_]*"  # a channel or group name (a column of signals.parquet)
DEFAULT_MAX_GAP_S = 0.1  # a sensor silent for longer than this would be interpolated across: refuse it
# a silence this long separates two trials of one log (`trial: k`); far above max_gap_s, so that a
# sensor's dropout fails the gap check instead of shifting every later trial's index
DEFAULT_PAUSE_S = 1.0
GIMBAL_LOCK_DEG = 80.0  # |pitch| beyond this: the ZYX angles of a quaternion are refused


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


class Problems:
    """The problems of one file, collected so that one run names them all: each block is checked on
    its own (`check`), and `raise_any` raises one InputError listing every problem found."""

    def __init__(self, where: object):
        self.where, self.found = where, []

    def check(self, parse, *args):
        try:
            return parse(*args)
        except InputError as err:
            self.found.append(err.problem)
            return None

    def add(self, problem: str) -> None:
        self.found.append(problem)

    def raise_any(self) -> None:
        if len(self.found) == 1:
            raise InputError(self.where, self.found[0])
        if self.found:
            listed = "; ".join(f"({k}) {problem}" for k, problem in enumerate(self.found, 1))
            raise InputError(self.where, f"{len(self.found)} problems: {listed}")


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
    unknown = sorted(str(k) for k in set(block) - set(required) - set(optional))
    problems = [f"lacks the key(s) {missing}"] if missing else []
    if unknown:  # a misspelt key shows up as both: name both, so the typo is plain
        problems.append(f"has unknown key(s) {unknown}; allowed: {sorted(required + optional)}")
    if problems:
        raise InputError(path, f"{context} {' and '.join(problems)}")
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
    frame_rate_hz: float | None  # the camera's; None without one
    camera: dict | None  # None: the rig has no camera; every recording then brings a label table
    box: dict
    max_gap_s: float
    pause_s: float  # a longer silence in any source separates two trials (`trial: k`)
    channels: tuple[dict, ...]  # {name, unit, group} of each channel the mapping feeds, as dataset.yaml lists them

    @property
    def channel_names(self) -> list[str]:
        return [c["name"] for c in self.channels]


RIG_REQUIRED = ("rate_hz", "box")
RIG_OPTIONAL = (  # frame_rate_hz: with a camera
    "max_gap_s",
    "pause_s",
    "own_channels",
    "channel_units",
    "camera",
    "frame_rate_hz",
)


def parse_rig(path: Path, raw: dict, feeds: list[tuple[str, str]]) -> Rig:
    """The rig block, with the channels that `feeds` (channel, where it comes from) give the dataset."""
    camera = None if raw.get("camera") is None else parse_camera(path, raw["camera"])
    if camera is not None and raw.get("frame_rate_hz") is None:
        raise InputError(path, "frame_rate_hz: the rate at which frames are taken is required with a camera")
    box = check_keys(path, raw["box"], "box", ("inner_mm",))
    inner = box["inner_mm"]
    if not isinstance(inner, list) or len(inner) != 3:
        raise InputError(path, f"box.inner_mm must be [x, y, z], got {inner!r}")
    for value in inner:
        positive(path, value, "box.inner_mm")
    max_gap_s = positive(path, raw.get("max_gap_s", DEFAULT_MAX_GAP_S), "max_gap_s")
    pause_s = positive(path, raw.get("pause_s", max(DEFAULT_PAUSE_S, max_gap_s)), "pause_s")
    if pause_s < max_gap_s:
        raise InputError(path, f"pause_s ({pause_s}) must be at least max_gap_s ({max_gap_s})")
    return Rig(
        rate_hz=positive(path, raw["rate_hz"], "rate_hz"),
        frame_rate_hz=None if camera is None else positive(path, raw["frame_rate_hz"], "frame_rate_hz"),
        camera=camera,
        box={"inner_mm": list(inner)},
        max_gap_s=max_gap_s,
        pause_s=pause_s,
        channels=with_raw_units(
            path,
            dataset_channels(path, feeds, parse_own_channels(path, raw.get("own_channels", {}))),
            raw.get("channel_units", {}),
        ),
    )


def parse_camera(path: Path, block: object) -> dict:
    camera = check_keys(path, block, "camera", CAMERA_KEYS)
    if camera["model"] != "pinhole":
        raise InputError(path, f"camera.model must be 'pinhole', got {camera['model']!r}")
    for key in CAMERA_KEYS[1:]:
        positive(path, camera[key], f"camera.{key}")
    return dict(camera)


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
    # quaternion only: the logged frame's orientation re-expressed for a frame fixed to it, rotated by
    # these intrinsic ZYX angles (deg): a way out of gimbal lock when the logged pitch sits near ±90°
    tool_rotation_deg: tuple[float, float, float] | None = None

    def finish(self, raw: np.ndarray) -> np.ndarray:
        """(n, k) raw values -> (n, len(channels)) channel values in the channels' units; a
        quaternion's angles unwrapped over the whole log (each recording is recentred once cut from
        it: importers.series.recentre)."""
        if self.kind == "quaternion":
            return quaternion_to_ypr(raw, self.tool_rotation_deg)
        return raw * self.scale + self.offset

    def turn_centres(self) -> tuple[float | None, ...]:
        """Per channel: the angle a recording's median is brought within ±180° of (quaternion angles),
        or None (every other channel)."""
        return tuple(self.centre_deg) if self.kind == "quaternion" else (None,) * len(self.channels)


def parse_tool_rotation(path: Path, spec: dict, context: str) -> tuple[float, float, float] | None:
    """Optional `tool_rotation_deg: [yaw, pitch, roll]` of a quaternion feed (default: none)."""
    if "tool_rotation_deg" not in spec:
        return None
    angles = spec["tool_rotation_deg"]
    if not isinstance(angles, list) or len(angles) != 3:
        raise InputError(path, f"{context}.tool_rotation_deg must be [yaw, pitch, roll] in degrees, got {angles!r}")
    return tuple(number(path, a, f"{context}.tool_rotation_deg") for a in angles)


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
    for channel, spec in block.items():  # unknown channel names fail in dataset_channels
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
                scale(path, spec, where),
                number(path, spec.get("offset", 0.0), f"{where}.offset"),
            )
        )
    return feeds


def scale(path: Path, spec: dict, context: str) -> float:
    """A feed's scale; 0 would record a constant where the sensor is absent, so it is refused."""
    value = number(path, spec.get("scale", 1.0), f"{context}.scale")
    if value == 0:
        raise InputError(
            path, f"{context}.scale is 0, which records a constant: leave an absent sensor's channels out instead"
        )
    return value


def channel_list(path: Path, value: object, context: str, length: int | None = None) -> tuple[str, ...]:
    if not isinstance(value, list) or not value or not all(isinstance(c, str) for c in value):
        raise InputError(path, f"{context} must be a list of channel names, got {value!r}")
    if length is not None and len(value) != length:
        raise InputError(path, f"{context} must list {length} channels, got {len(value)}")
    return tuple(value)


def parse_own_channels(path: Path, block: object) -> dict[str, dict]:
    """`own_channels: {name: {unit: u, group: g}}`: channels beyond the 30 known ones."""
    if not isinstance(block, dict):
        raise InputError(path, f"own_channels must map channel names to their unit and group, got {block!r}")
    own = {}
    for name, spec in block.items():
        where = f"own_channels.{name}"
        spec = check_keys(path, spec, where, ("unit", "group"))
        if not isinstance(name, str) or not re.fullmatch(NAME, name) or name in KNOWN or name == TIME_COLUMN:
            raise InputError(path, f"{where}: a name of letters, digits and _ that is not one of the 30 channels")
        if not all(isinstance(spec[k], str) for k in ("unit", "group")) or not re.fullmatch(NAME, spec["group"]):
            raise InputError(path, f"{where}: unit and group must be text, the group a name, got {spec!r}")
        own[name] = {"name": name, "unit": spec["unit"], "group": spec["group"]}
    return own


def dataset_channels(path: Path, feeds: list[tuple[str, str]], own: dict[str, dict]) -> tuple[dict, ...]:
    """The channels a mapping gives its dataset, each fed exactly once: any of the 30 known ones (in
    their order) and the mapping's own (in its order). `feeds` holds (channel, where it comes from).
    A sensor the lab lacks is simply not fed: its channels are absent, not zero."""
    fed: dict[str, str] = {}
    for channel, source in feeds:
        if channel not in KNOWN and channel not in own:
            raise InputError(
                path,
                f"'{channel}' (in {source}) is neither one of the 30 channels {CHANNEL_NAMES} "
                "nor declared under own_channels",
            )
        if channel in fed:
            raise InputError(path, f"channel '{channel}' is fed twice: by {fed[channel]} and by {source}")
        fed[channel] = source
    unfed = [name for name in own if name not in fed]
    if unfed:
        raise InputError(path, f"own_channels {unfed} are declared but fed by no source")
    if not fed:
        raise InputError(path, "the mapping feeds no channel")
    return tuple([c for c in CHANNELS if c["name"] in fed] + [own[name] for name in own])


def with_raw_units(path: Path, channels: tuple[dict, ...], block: object) -> tuple[dict, ...]:
    """`channel_units: {channel: unit}`: standard channels that the sensor reports in its own unit (ADC
    counts, volts before an amplifier's gain), recorded with that unit and marked raw_unit, not
    converted; models standardise each channel, so they read it alike (raw-format.md)."""
    if not isinstance(block, dict):
        raise InputError(path, f"channel_units must map channel names to units, got {block!r}")
    fed = {c["name"] for c in channels}
    for name, unit in block.items():
        if name not in KNOWN:
            raise InputError(path, f"channel_units.{name}: not one of the 30 channels; own_channels carry their unit")
        if name not in fed:
            raise InputError(path, f"channel_units.{name}: the mapping feeds no such channel")
        if not isinstance(unit, str) or not unit.strip():
            raise InputError(path, f"channel_units.{name} must be the unit as text, got {unit!r}")
    return tuple({**c, "unit": block[c["name"]], "raw_unit": True} if c["name"] in block else c for c in channels)


def turn_centres(feeds) -> tuple[float | None, ...]:
    """Feed.turn_centres of a source's feeds, channel by channel in feed order."""
    return tuple(c for feed in feeds for c in feed.turn_centres())


def quaternion_to_ypr(quat_xyzw: np.ndarray, tool_rotation_deg=None) -> np.ndarray:
    """(n, 4) x, y, z, w -> (n, 3) intrinsic ZYX yaw, pitch, roll in degrees, unwrapped over time.

    Unwrapping keeps an angle continuous where it crosses ±180° (a gripper pointing down sits at
    roll ≈ 180°): interpolation and min-max scaling would otherwise see a 360° jump. Each recording
    cut from the log is then shifted by whole turns so that its median lies within ±180° of the
    feed's `centre_deg` (importers.series.recentre): the same pose gets the same number in every
    recording, whichever side of ±180° it starts on and however many turns the log made before it.
    tool_rotation_deg: re-express each orientation R as R · R_tool first (Feed.tool_rotation_deg).
    """
    norms = np.linalg.norm(quat_xyzw, axis=1)
    if not (norms > 1e-9).all():
        raise ValueError(f"zero quaternion at sample {int(np.argmin(norms))}")
    rotation = Rotation.from_quat(quat_xyzw)
    if tool_rotation_deg is not None:
        rotation = rotation * Rotation.from_euler("ZYX", tool_rotation_deg, degrees=True)
    ypr = rotation.as_euler("ZYX", degrees=True)
    near_lock = np.abs(ypr[:, 1]) > GIMBAL_LOCK_DEG
    if near_lock.any():  # yaw and roll are ill-posed there: they jump and unwrap to thousands of degrees
        i = int(np.argmax(near_lock))
        raise ValueError(
            f"pitch reaches {ypr[i, 1]:.1f} deg at sample {i}, within {90 - GIMBAL_LOCK_DEG:g} deg of +-90 deg, where "
            "yaw and roll are ill-posed (gimbal lock); re-express it in a frame fixed to the hand whose pitch "
            f"stays away from +-90 deg with the feed's tool_rotation_deg, e.g. [0, {-90 if ypr[i, 1] > 0 else 90}, 0] "
            "(docs/import.md)"
        )
    return np.unwrap(ypr, period=360.0, axis=0)
