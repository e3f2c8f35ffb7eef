"""How the cost of the data and learning stages grows with the training set and the window length.

Runs the workflow (phase 1, transfer and phase 2 for head and none, one seed, a short fixed budget)
on twins with 8, 16 and 32 training sequences per object (test and untrained sets unchanged) at
window length 250, and on the 8-sequence twin at window lengths 100, 250 and 400. Each point is its
own dataset folder (cost-n<N>), so nothing of the default run is touched or reused. From the rules'
benchmark files it sums wall seconds per stage (data: simulation to windows; learning: phase 1,
transfer, phase 2) and reads phase 2's seconds per epoch and model from its history.
Writes benchmarks/results/cost_growth.json. Run: python benchmarks/cost_growth.py [--cores 2]
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import yaml
from record import this_command, write_record

REPO = Path(__file__).resolve().parents[1]
DATA_RULES = (
    "simulate_sequences",
    "simulate_snapshots",
    "describe_dataset",
    "ingest_sequences",
    "label_frames",
    "label_snapshots",
    "build_snapshot_set",
    "fit_scalers",
    "make_windows",
)
LEARNING_RULES = ("train_vision", "transfer_latent", "train_haptic")
BUDGET = {"phase1": {"epochs": 3, "patience": None}, "phase2": {"epochs": 3, "patience": None}}


def point_overrides(sequences: int, length: int) -> dict:
    """The settings of one point, over config/config.yaml: its own dataset, one seed, head and none."""
    return {
        "dataset": f"cost-n{sequences}",
        "simulation": {"sequences_per_object": {"train": sequences}},
        "windows": {"length": length},
        "learning": {"seeds": [0], "strategies": ["head", "none"], **BUDGET},
        "robustness": {"seeds": [0], "strategies": ["head", "none"]},  # must be among the reproduction's
    }


def run_point(sequences: int, length: int, cores: int, folder: Path) -> dict:
    overrides = point_overrides(sequences, length)
    dataset = overrides["dataset"]
    configfile = folder / f"{dataset}-L{length}.yaml"
    configfile.write_text(yaml.safe_dump(overrides))
    results = REPO / "results" / dataset
    shutil.rmtree(results / "benchmarks", ignore_errors=True)  # count only this point's jobs
    target = f"results/{dataset}/reproduction/summary.csv"
    start = time.perf_counter()
    subprocess.run(
        [
            sys.executable,
            "-m",
            "snakemake",
            target,
            "--cores",
            str(cores),
            "--quiet",
            "rules",
            "--configfile",  # last: it takes every following argument
            "config/config.yaml",
            str(configfile),
        ],
        cwd=REPO,
        check=True,
    )
    wall = time.perf_counter() - start
    seconds = {}
    for tsv in (results / "benchmarks").rglob("*.tsv"):
        rule = tsv.relative_to(results / "benchmarks").parts[0]
        seconds[rule] = seconds.get(rule, 0.0) + float(pd.read_csv(tsv, sep="\t")["s"].sum())
    history = pd.read_csv(results / "reproduction/phase2/none/seed0/history.csv")
    return {
        "train_sequences_per_object": sequences,
        "window_length": length,
        "wall_s": wall,
        "data_s": sum(seconds.get(r, 0.0) for r in DATA_RULES),
        "learning_s": sum(seconds.get(r, 0.0) for r in LEARNING_RULES),
        "rule_s": seconds,
        "phase2_s_per_epoch": float(history["seconds"].mean()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--out", default=str(REPO / "benchmarks/results/cost_growth.json"))
    args = parser.parse_args()
    points = [(8, 250), (16, 250), (32, 250), (8, 100), (8, 400)]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for sequences, length in points:
            row = run_point(sequences, length, args.cores, Path(tmp))
            rows.append(row)
            print(json.dumps({k: v for k, v in row.items() if k != "rule_s"}), flush=True)
    about = (
        "How the cost of the data and learning stages grows with the training set and the window length: the"
        f" workflow (phase 1, transfer and phase 2 for head and none, one seed, {BUDGET['phase2']['epochs']} epochs"
        " per phase) on twins of 8, 16 and 32 training sequences per object at window length 250 and of 8 at 100 and"
        " 400, each its own dataset; wall seconds, job-seconds per stage and rule, and phase 2's seconds per epoch."
    )
    numbers = {"cores": args.cores, "budget": BUDGET, "points": rows}
    write_record(args.out, "cost_growth", numbers, about=about, command=this_command("cost_growth"))


if __name__ == "__main__":
    main()
