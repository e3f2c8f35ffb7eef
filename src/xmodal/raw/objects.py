"""The object set: shape classes, geometry, size and mass of every object in the box.

Only the shape class is needed of every object. Geometry (is it a sphere, without an orientation)
and size are needed by a camera (to label its frames) and by the twin; mass and friction by the
twin only. A lab without a camera lists what it knows (docs/import.md); what the twin or the
labeller needs is checked where they need it."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from xmodal.core.errors import InputError
from xmodal.core.names import OBJECT_ID, check_name
from xmodal.core.yamlfile import read_yaml

GEOMETRY_SIZES = {"box": 3, "cylinder": 2, "sphere": 1}
TWIN_NEEDS = ("geometry", "size_mm", "mass_g")
# shape classes given as a list of names: label values spread evenly over the models' target range
LISTED_CLASSES_RANGE = (0.2, 0.8)


def resting_height_mm(geometry: str, size_mm) -> float:
    """Height of an object resting on the floor (prism flat, cylinder on its side)."""
    return size_mm[2] if geometry == "box" else size_mm[-1]


@dataclass(frozen=True)
class ObjectSpec:
    id: str
    set: str  # "train" or "untrained"
    shape: str  # shape class name
    shape_label: float
    geometry: str | None  # "box", "cylinder" or "sphere"; None: not given (not a sphere)
    size_mm: tuple[float, ...] | None
    mass_g: float | None
    friction: float

    def missing_for_twin(self) -> list[str]:
        """The keys the twin needs to simulate this object and the objects file leaves out."""
        return [key for key in TWIN_NEEDS if getattr(self, key) is None]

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
                "size_mm": None if o.size_mm is None else list(o.size_mm),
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
        classes = shape_class_values(raw["shape_classes"], source)
        entries = raw["objects"]
    except (KeyError, TypeError, AttributeError, ValueError) as err:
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
        geometry, size = entry.get("geometry"), entry.get("size_mm")
        if geometry is not None and geometry not in GEOMETRY_SIZES:
            raise InputError(where, f"geometry {geometry!r} is not one of {sorted(GEOMETRY_SIZES)}")
        if size is not None:
            size = _size(size, geometry, where)
        mass = entry.get("mass_g")
        seen.add(entry["id"])
        objects.append(
            ObjectSpec(
                id=str(entry["id"]),
                set=str(entry.get("set", "train")),
                shape=entry["shape"],
                shape_label=classes[entry["shape"]],
                geometry=geometry,
                size_mm=size,
                mass_g=None if mass is None else number(mass, "mass_g", where),
                friction=number(entry.get("friction", 0.4), "friction", where),
            )
        )
    return ObjectSet(classes, tuple(objects))


def _size(size: object, geometry: str | None, where: str) -> tuple[float, ...]:
    if geometry is None:
        raise InputError(where, "size_mm needs the object's geometry (box, cylinder or sphere) to be read")
    if not isinstance(size, list | tuple):
        raise InputError(where, f"size_mm must be a list, got {size!r}")
    size = tuple(number(s, "size_mm", where) for s in size)
    if len(size) != GEOMETRY_SIZES[geometry] or min(size, default=0) <= 0:
        raise InputError(where, f"size_mm for a {geometry} needs {GEOMETRY_SIZES[geometry]} positive values")
    if geometry != "sphere" and size[0] < size[1]:
        raise InputError(where, "size_mm must list the long edge first")
    return size


def shape_class_values(classes: object, source: str) -> dict[str, float]:
    """name -> label value: a mapping as given, or a list of names spread evenly over
    LISTED_CLASSES_RANGE in the listed order (the order is what the regression shape loss reads)."""
    if isinstance(classes, list):
        if not classes or len(set(map(str, classes))) != len(classes):
            raise InputError(source, f"shape_classes must list distinct names, got {classes!r}")
        low, high = LISTED_CLASSES_RANGE
        step = (high - low) / max(len(classes) - 1, 1)
        middle = (low + high) / 2
        return {str(c): middle if len(classes) == 1 else round(low + i * step, 6) for i, c in enumerate(classes)}
    return {str(k): float(v) for k, v in classes.items()}


def load_objects(path: str | Path) -> ObjectSet:
    path = Path(path)
    raw = read_yaml(path, "objects file")
    if not isinstance(raw, dict):
        raise InputError(path, "the objects file must be a YAML mapping")
    return parse_objects(raw, str(path))
