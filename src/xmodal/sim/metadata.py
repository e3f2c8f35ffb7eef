"""dataset.yaml of the simulated twin, derived from its simulation config."""

from __future__ import annotations

from xmodal.raw.format import dataset_metadata


def twin_metadata(name: str, sim: dict, objects: list[dict], shape_classes: dict) -> dict:
    """dataset.yaml of the simulated twin, from its simulation config."""
    cam = sim["camera"]
    w, l, h = sim["box"]["outer_mm"]
    wall = sim["box"]["wall_mm"]
    # pinhole camera above the inner floor centre, looking down the box's -z axis;
    # image columns grow with +x, image rows grow with -y.
    camera = {
        "model": "pinhole",
        "width_px": cam["width_px"],
        "height_px": cam["height_px"],
        "fovy_deg": cam["fovy_deg"],
        "height_mm": cam["height_mm"],
    }
    return dataset_metadata(
        name,
        "simulate",
        sim["rate_hz"],
        sim["frame_rate_hz"],
        objects,
        shape_classes,
        [w - 2 * wall, l - 2 * wall, h - 2 * wall],
        camera,
    )
