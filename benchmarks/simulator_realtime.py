"""Real-time factor of the twin on one core: simulated seconds per wall-clock second.

Writes benchmarks/results/simulator_realtime.json. Two numbers per object: `physics` (rollout plus
sensor synthesis, what a 50 Hz recording costs) and `with_frames` (plus the 10 Hz camera frames
that labelling needs). Run: `make benchmark` (or python benchmarks/simulator_realtime.py --steps 1000).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402
from record import this_command, write_record  # noqa: E402

from xmodal.core.seeding import generator  # noqa: E402
from xmodal.raw.objects import load_objects  # noqa: E402
from xmodal.sim.twin import Twin  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def measure(twin: Twin, steps: int, repeats: int) -> dict:
    sim = twin.sim
    physics, total = [], []
    for k in range(repeats):
        rng = generator(0, "benchmark", twin.obj.id, k)
        start = time.perf_counter()
        twin.record_sequence(rng, steps, render=False)
        physics.append(time.perf_counter() - start)
        rng = generator(0, "benchmark", twin.obj.id, k)
        start = time.perf_counter()
        twin.record_sequence(rng, steps)
        total.append(time.perf_counter() - start)
    seconds = steps / sim["rate_hz"]
    return {
        "simulated_s": seconds,
        "physics_rtf": seconds / float(np.median(physics)),
        "with_frames_rtf": seconds / float(np.median(total)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", default=str(REPO / "benchmarks/results/simulator_realtime.json"))
    args = parser.parse_args()
    config = yaml.safe_load((REPO / "config/config.yaml").read_text())
    objects = load_objects(REPO / config["data"]["objects_file"])
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core
    results = {}
    for oid in objects.ids("train"):
        twin = Twin(objects.get(oid), config["simulation"])
        twin.record_sequence(generator(0, "warm-up"), 50)
        results[oid] = measure(twin, args.steps, args.repeats)
        twin.close()
        print(
            f"{oid:18s} physics {results[oid]['physics_rtf']:6.1f}x "
            f" with frames {results[oid]['with_frames_rtf']:6.1f}x",
            flush=True,
        )
    summary = {
        "cores": 1,
        "steps": args.steps,
        "repeats": args.repeats,
        "physics_rtf_median": float(np.median([r["physics_rtf"] for r in results.values()])),
        "with_frames_rtf_median": float(np.median([r["with_frames_rtf"] for r in results.values()])),
        "goal_rtf": 30,
        "objects": results,
    }
    about = (
        "Real-time factor of the twin on one core, simulated seconds per wall-clock second, per training object"
        f" ({args.steps:,} steps, the median of {args.repeats} repeats): physics (rollout and sensor synthesis, what a"
        " 50 Hz recording costs) and with the 10 Hz camera frames that labelling needs."
    )
    versions = {"mujoco": mujoco.__version__}  # the one simulating, whatever the package metadata says
    command = this_command("simulator_realtime")
    write_record(args.out, "simulator_realtime", summary, about=about, command=command, versions=versions)
    print(json.dumps({k: v for k, v in summary.items() if k != "objects"}, indent=2))


if __name__ == "__main__":
    main()
