"""Which training sequences phase 2 and the references hold out for validation, per seed.

One function decides it, so that the models (learn.haptic, learn.trees) and the check the workflow
runs before any job (datasets.learnability) hold the same sequences out.
"""

from __future__ import annotations

import numpy as np

from xmodal.core.errors import InputError


def sequence_keys(objects: np.ndarray, recordings: np.ndarray) -> np.ndarray:
    """One key per window naming its sequence: recording names are only unique per object."""
    return np.char.add(np.char.add(objects.astype(str), "/"), recordings.astype(str))


def held_out_recordings(recordings_of: dict[str, list[str]], per_object: int, seed: int) -> dict[str, set[str]]:
    """The recordings of each object held out for validation under a seed: per_object of them, at most
    all but one. One draw per object, objects and recordings in sorted order."""
    rng = np.random.default_rng(seed)
    held = {}
    for obj in sorted(recordings_of):
        names = np.unique(np.asarray(recordings_of[obj], dtype=str))
        if len(names) < 2:
            raise InputError(
                f"{obj}", "phase 2 needs at least two training sequences per object (one is held out for validation)"
            )
        held[obj] = set(rng.choice(names, size=min(per_object, len(names) - 1), replace=False).tolist())
    return held


def validation_sequences(recordings: np.ndarray, objects: np.ndarray, per_object: int, seed: int) -> np.ndarray:
    """Mask of the windows whose whole sequence is held out for validation (per_object per object)."""
    objects, recordings = np.asarray(objects).astype(str), np.asarray(recordings).astype(str)
    recordings_of = {obj: recordings[objects == obj].tolist() for obj in np.unique(objects)}
    held = held_out_recordings(recordings_of, per_object, seed)
    held_keys = [f"{obj}/{rec}" for obj, names in held.items() for rec in names]
    return np.isin(sequence_keys(objects, recordings), held_keys)
