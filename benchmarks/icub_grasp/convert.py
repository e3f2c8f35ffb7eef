#!/usr/bin/env python3
"""Bring the iCub Grasp Dataset into xmodal: a public, camera-free, real tactile dataset to check
the learned models against the ExtraTrees reference on data the twin did not make.

Source: Soh, Su & Demiris, "Online spatio-temporal Gaussian process experts with application to
tactile classification", IROS 2012; github.com/clear-nus/icub_grasp_dataset at commit COMMIT. An
iCub hand grasps 10 objects 20 times each: 9 hand-joint encoders and 12 capacitive taxels on each of
the 5 fingertips, 4-24 time slices per grasp, no time stamps. Terms (its README.txt, "Copyright and
Usage"): free use and distribution keeping the copyright notice (Copyright 2012 Harold Soh), with a
request to cite the paper. The dataset is not copied into this repository; this script reads a
checkout of it and writes, under data/raw/ (ignored by git):

    data/raw/icub_grasp_import/   one CSV log per grasp, mapping.yaml, recordings.yaml, objects.yaml
    data/raw/icub_grasp/          the raw-format dataset, written by `xmodal import-csv` (docs/import.md)

Usage:
    git clone https://github.com/clear-nus/icub_grasp_dataset /tmp/icub && git -C /tmp/icub checkout COMMIT
    python benchmarks/icub_grasp/convert.py /tmp/icub
    snakemake --cores 2 --configfile benchmarks/icub_grasp/config.yaml
    python benchmarks/icub_grasp/summarise.py   # -> benchmarks/results/icub_grasp.json

Why a conversion step: each trial file is 7-line blocks per time slice (the 9 encoders; the
per-finger maximum; 12 taxels for each finger) after a -10000 marker, with no time column, which
import-csv cannot read. Decisions:
- RATE_HZ: the dataset gives no rate; each slice is one sample of a 10 Hz grid, and config.yaml sets
  the model rate (simulation.rate_hz) to the same value, so windows count the dataset's own slices.
- Objects: the 9 object classes; "none" (no object, 4-7 slices, too short for a window) and
  "full_coke" (which the dataset's README calls unreliable) are left out. Each object is its own shape
  class: shape accuracy is object recognition. Sizes and masses are nominal (the objects file
  requires them; nothing uses them without a camera).
- Split per object: grasps 3, 6, 9, 12, 15, 18 test, the other 14 train (2 held out for validation).
- Taxels: 255 - reading (grows with pressure), raw counts, own channels (group fingertips); the
  per-finger maximum line is derived from the taxels and left out. Encoders: own channels, deg.
- Labels: a fixed pose per recording (the rig has no camera): position and orientation are left out
  of every table by the evaluation.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

COMMIT = "87dceecaa2f8056025f2ad42b55cb5f46fb77229"
RATE_HZ = 10
ROOT = Path(__file__).resolve().parents[2]
WORK, OUT = ROOT / "data/raw/icub_grasp_import", ROOT / "data/raw/icub_grasp"
FINGERS = ["thumb", "index", "middle", "ring", "little"]
JOINTS = [f"j{k}" for k in range(7, 16)]  # iCub arm joints 7-15: the hand
TEST_TRIALS = {3, 6, 9, 12, 15, 18}

# id: (README description, geometry, size_mm, mass_g) -- sizes and masses are nominal placeholders
OBJECTS = {
    "empty_vitamin_water": ("plastic bottle, empty", "cylinder", [210, 70], 30),
    "med_vitamin_water": ("plastic bottle, half-full", "cylinder", [210, 70], 280),
    "full_vitamin_water": ("plastic bottle, full", "cylinder", [210, 70], 530),
    "empty_coke": ("soda can, empty", "cylinder", [115, 66], 15),
    "med_coke": ("soda can, half-full", "cylinder", [115, 66], 180),
    "blue_bear": ("teddy bear", "box", [250, 150, 100], 150),
    "monkey_toy": ("monkey soft-toy", "box", [250, 150, 100], 150),
    "book": ("hardcover book", "box", [240, 170, 30], 600),
    "lotion": ("bottle of lotion", "cylinder", [180, 50], 250),
}


def read_source(checkout: Path, path: str) -> bytes:
    """A file of the dataset as stored at COMMIT: from the checkout's git history when it has one."""
    if (checkout / ".git").exists():
        return subprocess.run(
            ["git", "-C", str(checkout), "show", f"{COMMIT}:{path}"], check=True, capture_output=True
        ).stdout
    return (checkout / path).read_bytes()


def parse_trial(text: str) -> list[list[float]]:
    """Rows of [9 encoders] + [5 x 12 taxel readings], one per 7-line time slice."""
    lines = [ln.split() for ln in text.splitlines() if ln.strip()]
    if not lines or lines[0] != ["-10000"]:
        raise ValueError("first line is not the -10000 marker")
    body = lines[1:]
    if len(body) % 7:
        raise ValueError(f"{len(body)} lines after the marker, not a multiple of 7")
    rows = []
    for i in range(0, len(body), 7):
        block = body[i : i + 7]
        enc, fingers = block[0], block[2:7]
        if len(enc) != 9 or len(block[1]) != 5 or any(len(f) != 12 for f in fingers):
            raise ValueError(f"slice {i // 7}: line lengths {[len(b) for b in block]}, expected 9, 5, 12 x 5")
        rows.append([float(v) for v in enc] + [float(v) for f in fingers for v in f])
    return rows


def yaml_dump(data, path: Path, header: str) -> None:
    import yaml

    path.write_text(header + yaml.safe_dump(data, sort_keys=False, width=120))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("checkout", type=Path, help="a checkout of the dataset's repository (or a copy of its files)")
    ap.add_argument("--xmodal", default=str(Path(sys.executable).with_name("xmodal")))
    args = ap.parse_args()

    shutil.rmtree(WORK, ignore_errors=True)
    csv_dir, imp = WORK / "csv", WORK
    csv_dir.mkdir(parents=True)
    # the dataset's terms travel with the converted copy
    (WORK / "README.txt").write_bytes(read_source(args.checkout, "README.txt"))
    (WORK / "SOURCE.txt").write_text(
        f"github.com/clear-nus/icub_grasp_dataset at commit {COMMIT}\n"
        "Copyright 2012 Harold Soh; terms: README.txt, section 'Copyright and Usage'.\n"
    )

    taxels = [f"{f}_{k}" for f in FINGERS for k in range(1, 13)]
    header = ["t", *JOINTS, *taxels]
    sequences, counts = [], {}
    for obj in OBJECTS:
        for trial in range(1, 21):
            rel = f"iCubGraspDataset/{obj}_{trial}.txt"
            raw = read_source(args.checkout, rel)
            rows = parse_trial(raw.decode())
            log = csv_dir / f"{obj}_{trial:02d}.csv"
            with log.open("w") as fh:
                fh.write(",".join(header) + "\n")
                for k, row in enumerate(rows):
                    fh.write(",".join([repr(k / RATE_HZ), *(repr(v) for v in row)]) + "\n")
            split = "test" if trial in TEST_TRIALS else "train"
            sequences.append(
                {
                    "split": split,
                    "object": obj,
                    "path": f"csv/{log.name}",
                    "name": f"{split}-{obj}-{trial:02d}",
                    "pose": {"x_mm": 0, "y_mm": 0, "theta_deg": 0},
                }
            )
            counts[obj] = counts.get(obj, []) + [len(rows)]

    mapping = {
        "rate_hz": RATE_HZ,
        "frame_rate_hz": RATE_HZ,  # no camera: not used, but the rig block requires it
        "max_gap_s": 0.5,  # the grid is exact (k / RATE_HZ); a generous bound, no real gaps exist
        "pause_s": 1.0,
        "box": {"inner_mm": [300, 300, 300]},  # no box in this experiment: a nominal placeholder
        "time": {"column": "t", "scale": 1.0},
        "own_channels": {
            **{f"hand_{j}": {"unit": "deg", "group": "hand_joints"} for j in JOINTS},
            **{f"tip_{t}": {"unit": "counts", "group": "fingertips"} for t in taxels},
        },
        "columns": {
            **{f"hand_{j}": j for j in JOINTS},
            **{f"tip_{t}": {"column": t, "scale": -1, "offset": 255} for t in taxels},
        },
    }
    yaml_dump(
        mapping,
        imp / "mapping.yaml",
        "# iCub hand (clear-nus/icub_grasp_dataset) -> xmodal raw format; by benchmarks/icub_grasp/convert.py.\n"
        "# No camera (labels: a fixed pose per recording). tip_*: 255 - raw capacitive reading.\n",
    )
    objects = {
        "shape_classes": {obj: round(0.1 + 0.1 * i, 2) for i, obj in enumerate(OBJECTS)},
        "objects": [
            {"id": obj, "set": "train", "shape": obj, "geometry": g, "size_mm": s, "mass_g": m, "friction": 0.4}
            for obj, (_, g, s, m) in OBJECTS.items()
        ],
    }
    yaml_dump(
        objects,
        imp / "objects.yaml",
        "# The 9 objects of the iCub Grasp Dataset, each its own shape class (object recognition).\n"
        "# size_mm and mass_g are NOMINAL PLACEHOLDERS (not in the dataset; required by the schema, unused\n"
        "# without a camera). " + "; ".join(f"{o}: {d}" for o, (d, *_) in OBJECTS.items()) + "\n",
    )
    recordings = {"name": "icub_grasp", "objects_file": "objects.yaml", "sequences": sequences}
    yaml_dump(recordings, imp / "recordings.yaml", "# Which CSV log holds which object, in which split.\n")

    for obj, n in counts.items():
        print(f"{obj}: {len(n)} grasps, {min(n)}-{max(n)} slices")
    cmd = [
        args.xmodal,
        "import-csv",
        "--mapping",
        str(imp / "mapping.yaml"),
        "--recordings",
        str(imp / "recordings.yaml"),
        "--out",
        str(OUT),
    ]
    print("+", " ".join(cmd), flush=True)
    return subprocess.run(cmd).returncode


if __name__ == "__main__":
    sys.exit(main())
