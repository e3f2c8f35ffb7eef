"""The object set: shape classes, geometry, size and mass of every object in the box."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from xmodal.core.errors import InputError
from xmodal.core.names import OBJECT_ID, check_name
from xmodal.core.yamlfile import read_yaml

GEOMETRY_SIZES = {"box": 3, "cylinder": 2, "sphere": 1}


def resting_height_mm(geometry: str, size_mm) -> float:
    """Height of an object resting on the floor (prism flat, cylinder on its side)."""
    return size_mm[2] if geometry == "box" else size_mm[-1]


@dataclass(frozen=True)
class ObjectSpec:
    id: str
    set: str  # "train" or "untrained"
    shape: str  # shape class name
    shape_label: float
    geometry: str  # "box", "cylinder" or "sphere"
    size_mm: tuple[float, ...]
    mass_g: float
    friction: float

    @property
    def is_sphere(self) -> bool:
        return self.geometry == "sphere"

    @property
    def height_mm(self) -> float:
        """Height of the object resting on the floor (prism flat, cylinder on its side)."""
        return resting_height_mm(self.geometry, self.size_mm)

    @property
    def footprint_radius_mm(self) -> float:
        """Radius of the circle that holds the object's footprint, for placement inside the walls."""
        if self.geometry == "sphere":
            return self.size_mm[0] / 2
        length, width = self.size_mm[0], self.size_mm[1]
        return 0.5 * (length**2 + width**2) ** 0.5


@dataclass(frozen=True)
class ObjectSet:
    shape_classes: dict[str, float]
    objects: tuple[ObjectSpec, ...]

    def get(self, object_id: str) -> ObjectSpec:
        for obj in self.objects:
            if obj.id == object_id:
                return obj
        raise KeyError(f"unknown object {object_id!r}")

    def ids(self, which: str) -> list[str]:
        return [o.id for o in self.objects if o.set == which]

    def to_records(self) -> list[dict]:
        return [
            {
                "id": o.id,
                "set": o.set,
                "shape": o.shape,
                "shape_label": o.shape_label,
                "geometry": o.geometry,
                "size_mm": list(o.size_mm),
                "mass_g": o.mass_g,
                "friction": o.friction,
            }
            for o in self.objects
        ]


def number(value: object, key: str, where: str) -> float:
    """A finite number (not a boolean, not a string); an InputError naming the entry and key otherwise."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(where, f"{key} must be a finite number, got {value!r}")
    return float(value)


def parse_objects(raw: dict, source: str = "objects") -> ObjectSet:
    """Build an ObjectSet from the parsed YAML of an objects file, with checks that name the entry."""
    try:
        classes = {str(k): float(v) for k, v in raw["shape_classes"].items()}
        entries = raw["objects"]
    except (KeyError, TypeError, AttributeError) as err:
        raise InputError(source, f"needs 'shape_classes' and 'objects' ({err})") from err
    if not isinstance(entries, list):
        raise InputError(source, f"'objects' must be a list, got {type(entries).__name__}")
    objects, seen = [], set()
    for i, entry in enumerate(entries):
        where = f"{source}: objects[{i}]"
        if not isinstance(entry, dict):
            raise InputError(where, f"must be a mapping, got {entry!r}")
        check_name(entry.get("id"), "object id", where, OBJECT_ID)  # ids become folder names
        if entry.get("id") in seen:
            raise InputError(where, f"duplicate object id {entry.get('id')!r}")
        if entry.get("shape") not in classes:
            raise InputError(where, f"shape {entry.get('shape')!r} is not one of {sorted(classes)}")
        geometry = entry.get("geometry")
        if geometry not in GEOMETRY_SIZES:
            raise InputError(where, f"geometry {geometry!r} is not one of {sorted(GEOMETRY_SIZES)}")
        size = tuple(number(s, "size_mm", where) for s in entry.get("size_mm", ()))
        if len(size) != GEOMETRY_SIZES[geometry] or min(size, default=0) <= 0:
            raise InputError(where, f"size_mm for a {geometry} needs {GEOMETRY_SIZES[geometry]} positive values")
        if geometry != "sphere" and size[0] < size[1]:
            raise InputError(where, "size_mm must list the long edge first")
        seen.add(entry["id"])
        objects.append(
            ObjectSpec(
                id=str(entry["id"]),
                set=str(entry.get("set", "train")),
                shape=entry["shape"],
                shape_label=classes[entry["shape"]],
                geometry=geometry,
                size_mm=size,
                mass_g=number(entry.get("mass_g"), "mass_g", where),
                friction=number(entry.get("friction", 0.4), "friction", where),
            )
        )
    return ObjectSet(classes, tuple(objects))


def load_objects(path: str | Path) -> ObjectSet:
    path = Path(path)
    raw = read_yaml(path, "objects file")
    if not isinstance(raw, dict):
        raise InputError(path, "the objects file must be a YAML mapping")
    return parse_objects(raw, str(path))
