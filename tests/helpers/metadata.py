"""Dataset metadata for tests that need only a few of its fields."""

from __future__ import annotations

from xmodal.raw.format import dataset_metadata
from xmodal.raw.metadata import DatasetMetadata, parse_metadata

SHAPE_CLASSES = {"prism": 0.2, "cylinder": 0.35, "large_sphere": 0.5, "medium_sphere": 0.65, "small_sphere": 0.8}
INNER_MM = [87.4, 107.4, 57.4]
CAMERA = {"model": "pinhole", "width_px": 96, "height_px": 96, "fovy_deg": 30.0, "height_mm": 250.0}


def small_metadata(objects: dict[str, str] | None = None) -> DatasetMetadata:
    """The twin's box, camera and shape classes, with objects given as {id: geometry}."""
    return parse_metadata(small_metadata_record(objects))


def small_metadata_record(objects: dict[str, str] | None = None) -> dict:
    """small_metadata as dataset.yaml holds it, for a test that needs the file."""
    records = [
        {"id": oid, "geometry": geometry, "size_mm": [60, 30, 20], "shape_label": 0.2}
        for oid, geometry in (objects or {}).items()
    ]
    return dataset_metadata("test", "simulate", 50, 10, records, SHAPE_CLASSES, INNER_MM, CAMERA)
