"""Whether a recorded dataset leaves phase 2 something to learn, decided before any job runs.

A lab may record few training sequences of an object, each in one fixed pose (a label table of equal
rows). Phase 2 holds whole sequences out for validation, and what is left may then hold one pose of
one shape: every model would fit constants (the balanced-loss models stop, the others train on
nothing without a word). This reads each training recording's label table, applies the same
hold-out as the models (datasets.splits) for every seed of every experiment, and refuses the
dataset, naming the recordings and the way out, when no target varies in what is left.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from xmodal.core.errors import InputError
from xmodal.datasets.splits import held_out_recordings
from xmodal.ingest.signals import read_label_table, recordings_in
from xmodal.raw.format import LABEL_TABLE, sequence_shard
from xmodal.raw.metadata import DatasetMetadata

# below this a target's spread over the training labels counts as none (mm; sin/cos of 2θ; shape label)
NO_SPREAD = 1e-6


@dataclass(frozen=True)
class HoldOut:
    """How one experiment's phase 2 holds training sequences out: per seed, per_object of each object."""

    experiment: str
    seeds: tuple[int, ...]
    per_object: int
    train_sequences: int | None  # the first n recordings of each object by name; None: all


@dataclass(frozen=True)
class RecordingLabels:
    object_id: str
    name: str
    x_mm: np.ndarray
    y_mm: np.ndarray
    theta_deg: np.ndarray  # NaN for a sphere


def training_labels(root: Path, meta: DatasetMetadata, train_ids: list[str]) -> dict[str, list[RecordingLabels]] | None:
    """Each training object's recordings with their label tables; None when any recording is labelled
    from camera frames (its poses are known only after labelling, and a camera sees them move)."""
    labels = {}
    for oid in train_ids:
        obj = meta.object(oid)
        labels[oid] = []
        for rec in recordings_in(sequence_shard(root, "train", oid)):
            if not (rec / LABEL_TABLE).is_file():
                return None
            table = read_label_table(rec / LABEL_TABLE, obj.is_sphere)
            theta = np.full(len(table), np.nan) if obj.is_sphere else table["theta_deg"].to_numpy(dtype=float)
            labels[oid].append(
                RecordingLabels(oid, rec.name, table["x_mm"].to_numpy(float), table["y_mm"].to_numpy(float), theta)
            )
    return labels


def varying_targets(recordings: list[RecordingLabels], meta: DatasetMetadata) -> list[str]:
    """The targets whose value differs somewhere over these recordings' labels."""
    x = np.concatenate([r.x_mm for r in recordings])
    y = np.concatenate([r.y_mm for r in recordings])
    theta = np.concatenate([r.theta_deg for r in recordings])
    theta = theta[np.isfinite(theta)]
    shapes = np.array([meta.object(r.object_id).shape_label for r in recordings])
    spreads = {
        "position": max(np.ptp(x), np.ptp(y)),
        # the models read sin 2θ and cos 2θ: angles half a turn apart are one orientation
        "orientation": max(np.ptp(np.sin(np.radians(2 * theta))), np.ptp(np.cos(np.radians(2 * theta))))
        if len(theta)
        else 0.0,
        "shape": np.ptp(shapes),
    }
    return [name for name, spread in spreads.items() if spread > NO_SPREAD]


def check_something_to_learn(root: Path | str, meta: DatasetMetadata, train_ids: list[str], plans: list[HoldOut]):
    """Refuse a dataset where, for some seed of some experiment, the training recordings left after the
    validation hold-out vary in no target. Datasets labelled from camera frames are not checked here."""
    root = Path(root)
    labels = training_labels(root, meta, train_ids)
    if labels is None:
        return
    for plan in plans:
        used = {oid: recs[: plan.train_sequences] for oid, recs in labels.items()}
        for seed in plan.seeds:
            held = held_out_recordings(
                {oid: [r.name for r in recs] for oid, recs in used.items()}, plan.per_object, seed
            )
            left = [r for oid, recs in used.items() for r in recs if r.name not in held[oid]]
            if not varying_targets(left, meta):
                raise InputError(root / "sequences" / "train", _nothing_to_learn(plan, seed, left, used))


def _nothing_to_learn(plan: HoldOut, seed: int, left: list[RecordingLabels], used: dict) -> str:
    counts = ", ".join(f"{oid}: {len(recs)}" for oid, recs in used.items())
    names = ", ".join(f"{r.object_id}/{r.name}" for r in left)
    return (
        f"nothing to learn: phase 2 holds {plan.per_object} training recording(s) per object out for validation "
        f"(learning.phase2.val_sequences_per_object), and for seed {seed} of experiment {plan.experiment!r} what is "
        f"left ({names}) holds one pose of one shape, so no target varies (position, orientation, shape); every "
        f"model would fit constants. Training recordings per object: {counts}. Record more training recordings "
        "in other poses (with three recordings in three poses, two are left after the hold-out), record the "
        "object moving (a label table with more than one pose), or add training objects of another shape"
    )
