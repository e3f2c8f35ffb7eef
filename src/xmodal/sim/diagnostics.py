"""Physics checks on simulated recordings: wall hits per sequence, penetration, distance travelled."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from xmodal.ingest.signals import recordings_in
from xmodal.raw.metadata import DatasetMetadata, DatasetObject

TOUCH_MM = 1.0  # closer than this to a wall counts as touching it
DEBOUNCE_STEPS = 5  # contact onsets chatter when round objects roll: merge onsets closer than 0.1 s


def wall_gap_mm(truth: pd.DataFrame, obj: DatasetObject, inner_mm: tuple[float, ...]) -> np.ndarray:
    """Distance (n,) from the object's footprint to the nearest wall; negative means penetration."""
    size = obj.size_mm
    if obj.is_sphere:
        ext_x = ext_y = np.full(len(truth), size[0] / 2)
    else:
        theta = np.radians(truth["theta_deg"].to_numpy())
        half_l, half_w = size[0] / 2, size[1] / 2
        ext_x = np.abs(np.cos(theta)) * half_l + np.abs(np.sin(theta)) * half_w
        ext_y = np.abs(np.sin(theta)) * half_l + np.abs(np.cos(theta)) * half_w
    gap_x = inner_mm[0] / 2 - np.abs(truth["x_mm"].to_numpy()) - ext_x
    gap_y = inner_mm[1] / 2 - np.abs(truth["y_mm"].to_numpy()) - ext_y
    return np.minimum(gap_x, gap_y)


def wall_hits(gap: np.ndarray) -> int:
    onsets = np.flatnonzero(np.diff((gap < TOUCH_MM).astype(int)) == 1)
    if len(onsets) == 0:
        return 0
    return int(1 + np.sum(np.diff(onsets) > DEBOUNCE_STEPS))


def sequence_physics(shards: list, meta: DatasetMetadata, out_csv: Path | str, out_json: Path | str) -> dict:
    rows = []
    for shard in shards:
        shard = Path(shard)
        obj = meta.object(shard.name, shard)
        for rec in recordings_in(shard):
            truth = pd.read_parquet(rec / "truth.parquet")
            gap = wall_gap_mm(truth, obj, meta.box_inner_mm)
            rows.append(
                {
                    "split": shard.parent.name,
                    "object": obj.id,
                    "recording": rec.name,
                    "wall_hits": wall_hits(gap),
                    "max_penetration_mm": float(max(0.0, -gap.min())),
                    "travel_mm": float(np.hypot(np.diff(truth["x_mm"]), np.diff(truth["y_mm"])).sum()),
                }
            )
    table = pd.DataFrame(rows)
    table.to_csv(out_csv, index=False)
    per_object = table.groupby("object").agg(
        hits_min=("wall_hits", "min"),
        hits_median=("wall_hits", "median"),
        hits_max=("wall_hits", "max"),
        penetration_max_mm=("max_penetration_mm", "max"),
    )
    summary = {
        "sequences": int(len(table)),
        "sequences_without_wall_hit": int((table["wall_hits"] == 0).sum()),
        "wall_hits_min": int(table["wall_hits"].min()),
        "wall_hits_median": float(table["wall_hits"].median()),
        "wall_hits_max": int(table["wall_hits"].max()),
        "max_penetration_mm": float(table["max_penetration_mm"].max()),
        "per_object": per_object.reset_index().to_dict(orient="records"),
    }
    Path(out_json).write_text(json.dumps(summary, indent=2))
    return summary
