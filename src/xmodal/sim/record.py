"""Write simulated recordings in the raw format, one shard (split x object) per call."""

from __future__ import annotations

import logging
import time
from pathlib import Path

import pandas as pd

from xmodal.core.seeding import generator
from xmodal.raw.format import atomic_directory, recording_id, write_image, write_sequence
from xmodal.raw.objects import ObjectSpec
from xmodal.sim.twin import Twin

log = logging.getLogger("xmodal.sim")


def simulate_sequences(out_dir: Path | str, obj: ObjectSpec, sim: dict, split: str, count: int, first: int = 0) -> None:
    """Record `count` swinging sequences of one object into out_dir/<recording>/: recordings first,
    first + 1, ... of the split (the pool of extra training sequences continues the train split's)."""
    twin = Twin(obj, sim)
    steps = sim["sequence_steps"]
    with atomic_directory(out_dir) as scratch:
        for k in range(first, first + count):
            rid = recording_id(split, obj.id, k)
            start = time.perf_counter()
            signals, frames, truth = twin.record_sequence(generator(sim["seed"], "sequence", split, obj.id, k), steps)
            write_sequence(scratch / rid, signals, frames, truth)
            elapsed = time.perf_counter() - start
            log.info(
                "%s: %d/%d, %.1f s simulated in %.2f s (%.0fx real time)",
                rid,
                k + 1 - first,
                count,
                steps / sim["rate_hz"],
                elapsed,
                steps / sim["rate_hz"] / elapsed,
            )
    twin.close()


def simulate_snapshots(out_dir: Path | str, obj: ObjectSpec, sim: dict, split: str, count: int) -> None:
    """Still images of the open box with the object at random poses, plus their truth."""
    twin = Twin(obj, sim)
    rows = []
    with atomic_directory(out_dir) as scratch:
        for k in range(count):
            rid = recording_id(split, obj.id, k)
            image, truth = twin.snapshot(generator(sim["seed"], "snapshot", split, obj.id, k))
            write_image(scratch / f"{rid}.png", image)
            rows.append({"file": f"{rid}.png", **truth})
        pd.DataFrame(rows).to_csv(scratch / "truth.csv", index=False)
        log.info("%s/%s: %d snapshots", split, obj.id, count)
    twin.close()
