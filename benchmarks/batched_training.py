"""Per-seed cost of training K seeds as one batched computation against each seed alone.

Phase 2: `train_haptic` on the paper-scale windows (data/processed/twin/windows/L250_S50, made by
the default run or `snakemake --cores 2 data/processed/twin/windows/L250_S50/train.npz ...`) for
a few epochs without early stopping, once with all seeds batched and once per seed alone, in this
process with one thread. Optionally (--before REF) the same single-seed job of an older commit,
run from a git worktree, as the "before" figure. The batched models' final metrics are compared
with the lone ones (they agree to float32 rounding, see tests/learn/test_learning.py).

Phase 1: `train_vision` per seed, and a probe of what batching would cost there: the VAE's
convolution stack for K models as one grouped convolution against one model's stack.

FLOP rates are matmul/convolution FLOPs over wall time, as a fraction of a measured one-thread
matmul ceiling. Writes benchmarks/results/batched_training.json.
Run: python benchmarks/batched_training.py [--seeds 10] [--epochs 4] [--before 7bc6684]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
from phase2_epoch import epoch_flops, matmul_ceiling_gflops  # the sibling benchmark (same folder)
from record import this_command, write_record
from torch import nn

from xmodal.learn.haptic import curve_windows, seed_outputs, train_haptic
from xmodal.learn.vision import train_vision
from xmodal.raw.metadata import read_metadata

REPO = Path(__file__).resolve().parents[1]
WINDOWS = REPO / "data/processed/twin/windows/L250_S50"
SNAPSHOTS = REPO / "data/processed/twin/snapshots"
SCALERS = REPO / "data/processed/twin/scalers.json"
METADATA = REPO / "data/raw/twin/dataset.yaml"
PHASE2 = {
    "model": "lstm",
    "shape_loss": "regression",
    "channels": "all",
    "hidden": 15,
    "encoder_hidden": 128,
    "min_epochs": 0,
    "patience": None,
    "batch_size": 64,
    "lr": 0.003,
    "loss_balance": "none",
    "val_sequences_per_object": 1,
    "distill_weight": 1.0,
    "curve_every": 4,
    "threads": 1,
}
PHASE1 = {
    "alpha": 0.25,
    "beta": 0.5,
    "latent_dim": 15,
    "patience": None,
    "batch_size": 32,
    "lr": 0.001,
    "val_fraction": 0.1,
    "threads": 1,
}


def phase2_epoch_gflop(fit: int, evaluated: int, steps: int = 250, channels: int = 30) -> float:
    """Matmul GFLOP of one model's epoch: training windows forward + backward, evaluated ones forward."""
    return (epoch_flops(fit, steps, channels, 128, 15) + epoch_flops(evaluated, steps, channels, 128, 15) / 3) / 1e9


def windows() -> dict:
    return {s: str(WINDOWS / f"{s}.npz") for s in ("train", "test")}


def time_phase2(seeds: list[int], epochs: int, out: Path) -> tuple[float, list[dict]]:
    params = {**PHASE2, "epochs": epochs}
    start = time.perf_counter()
    metrics = train_haptic(
        windows(),
        [None] * len(seeds),
        "none",
        read_metadata(METADATA),
        params,
        seeds,
        [seed_outputs(out, seed) for seed in seeds],
        window={"length": 250, "stride": 50, "rate_hz": 50},
        scalers=SCALERS,
        checkpoint=out / "resume.pt",
    )
    return time.perf_counter() - start, metrics


BEFORE_JOB = """
import json, sys, time
from xmodal.learn.haptic import train_haptic
from xmodal.raw.metadata import read_metadata
job = json.loads(sys.argv[1])
files = {name: f"{job['out']}/{name}" for name in ("model", "history", "metrics", "predictions", "checkpoint")}
start = time.perf_counter()
train_haptic(job["windows"], None, "none", read_metadata(job["metadata"]), job["params"], files,
             window={"length": 250, "stride": 50, "rate_hz": 50}, scalers=job["scalers"])
print(time.perf_counter() - start)
"""


def time_before(ref: str, epochs: int, tmp: Path) -> float:
    """One seed's phase-2 job as commit `ref` trains it (before batching), in its own worktree."""
    tree = tmp / "before"
    subprocess.run(
        ["git", "-C", str(REPO), "worktree", "add", "--detach", str(tree), ref], check=True, capture_output=True
    )
    try:
        (tmp / "before_out").mkdir()
        job = {
            "windows": windows(),
            "metadata": str(METADATA),
            "scalers": str(SCALERS),
            "params": {**PHASE2, "epochs": epochs, "seed": 0},
            "out": str(tmp / "before_out"),
        }
        result = subprocess.run(
            [sys.executable, "-c", BEFORE_JOB, json.dumps(job)],
            env={"PYTHONPATH": str(tree / "src"), "PATH": "/usr/bin:/bin"},
            capture_output=True,
            text=True,
            check=True,
        )
        return float(result.stdout.strip().splitlines()[-1])
    finally:
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)], check=True)


def conv_stacks(k: int) -> tuple[nn.Module, nn.Module]:
    """The VAE's encoder and decoder convolutions for k models as grouped convolutions."""
    c = (3, 16, 32, 64, 128)
    enc = [
        m
        for i in range(4)
        for m in (nn.Conv2d(k * c[i], k * c[i + 1], 4, 2, 1, groups=k), nn.BatchNorm2d(k * c[i + 1]), nn.ReLU())
    ]
    r = tuple(reversed(c))
    dec = [
        m
        for i in range(4)
        for m in (
            nn.ConvTranspose2d(k * r[i], k * r[i + 1], 4, 2, 1, groups=k),
            nn.BatchNorm2d(k * r[i + 1]),
            nn.ReLU(),
        )
    ]
    return nn.Sequential(*enc), nn.Sequential(*dec)


def time_conv_step(k: int, batch: int = 32, repeats: int = 3) -> float:
    enc, dec = conv_stacks(k)
    x, z = torch.rand(batch, 3 * k, 96, 96), torch.rand(batch, 128 * k, 6, 6)

    def step():
        enc.zero_grad()
        dec.zero_grad()
        (enc(x).sum() + dec(z).sum()).backward()

    step()
    start = time.perf_counter()
    for _ in range(repeats):
        step()
    return (time.perf_counter() - start) / repeats


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--epochs", type=int, default=4)
    parser.add_argument("--phase1-epochs", type=int, default=3)
    parser.add_argument("--before", help="git ref whose single-seed phase-2 job is timed as the 'before' figure")
    parser.add_argument("--out", default=str(REPO / "benchmarks/results/batched_training.json"))
    args = parser.parse_args()
    if not (WINDOWS / "train.npz").exists():
        sys.exit(f"{WINDOWS} is missing: run the default workflow's data stage first (see this file's docstring)")
    torch.set_num_threads(1)
    torch.set_flush_denormal(True)
    ceiling = matmul_ceiling_gflops(threads=1)
    seeds = list(range(args.seeds))
    summary: dict = {
        "threads": 1,
        "seeds": args.seeds,
        "epochs": args.epochs,
        "matmul_ceiling_gflops": ceiling,
    }
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        batched_s, batched = time_phase2(seeds, args.epochs, tmp / "batched")
        print(f"phase 2, {args.seeds} seeds batched: {batched_s:.1f} s", flush=True)
        alone_s, alone = 0.0, []
        for seed in seeds:
            seconds, metrics = time_phase2([seed], args.epochs, tmp / f"alone{seed}")
            alone_s += seconds
            alone += metrics
            print(f"phase 2, seed {seed} alone: {seconds:.1f} s", flush=True)
        curve = len(curve_windows(np.load(windows()["test"]), PHASE2["curve_every"]))
        fit, evaluated = batched[0]["train_windows"], batched[0]["val_windows"] + curve
        gflop = phase2_epoch_gflop(fit, evaluated) * args.epochs  # the final predictions are left out
        differences = [
            abs(b["test"][key] - a["test"][key])
            for b, a in zip(batched, alone)
            for key in ("position_error_mm", "orientation_error_deg", "shape_accuracy")
        ]
        phase2 = {
            "batched_s_per_seed": batched_s / args.seeds,
            "alone_s_per_seed": alone_s / args.seeds,
            "per_seed_speedup": alone_s / batched_s,
            "goal_per_seed_speedup": 4.0,
            "batched_fraction_of_ceiling": gflop / (batched_s / args.seeds) / ceiling,
            "alone_fraction_of_ceiling": gflop / (alone_s / args.seeds) / ceiling,
            "max_test_metric_difference_batched_vs_alone": max(differences),
        }
        if args.before:
            before_s = time_before(args.before, args.epochs, tmp)
            print(f"phase 2, seed 0 alone at {args.before}: {before_s:.1f} s", flush=True)
            phase2.update(
                before_ref=args.before,
                before_s_per_seed=before_s,
                per_seed_speedup_vs_before=before_s / (batched_s / args.seeds),
                # the old job evaluated every test window each epoch
                before_fraction_of_ceiling=phase2_epoch_gflop(fit, batched[0]["val_windows"] + batched[0]["test"]["n"])
                * args.epochs
                / before_s
                / ceiling,
            )
        summary["phase2"] = phase2
        start = time.perf_counter()
        out = {k: str(tmp / f"p1.{k}") for k in ("model", "history", "metrics", "latents", "checkpoint")}
        train_vision(
            SNAPSHOTS / "train.npz",
            SNAPSHOTS / "test.npz",
            read_metadata(METADATA),
            {**PHASE1, "epochs": args.phase1_epochs, "seed": 0},
            out,
        )
        phase1_s = time.perf_counter() - start
        print(f"phase 1, one seed: {phase1_s:.1f} s", flush=True)
    one, grouped = time_conv_step(1), time_conv_step(args.seeds)
    summary["phase1"] = {
        "s_per_seed": phase1_s,
        "epochs": args.phase1_epochs,
        "conv_step_alone_s": one,
        "conv_step_grouped_s_per_model": grouped / args.seeds,
        "grouped_per_model_speedup": one / (grouped / args.seeds),
        "goal_per_seed_speedup": 2.0,
    }
    about = (
        f"Phase 2's train_haptic on the paper-scale windows with {args.seeds} seeds batched against each seed alone"
        f" ({args.epochs} epochs without early stop, one thread), the batched models' test metrics against the lone"
        f" ones; phase 1's train_vision for one seed ({args.phase1_epochs} epochs), and the VAE's convolutions for"
        f" {args.seeds} models as one grouped convolution against one model's. FLOP rates against the one-thread"
        " matmul ceiling measured in the same run."
    )
    record = write_record(args.out, "batched_training", summary, about=about, command=this_command("batched_training"))
    print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
