"""What mixed precision would give phase 1: one VAE training step (a batch of 32 snapshots, 96 x 96,
the paper's loss) in float32, float32 with channels_last, bfloat16 autocast, and both.

Phase 1 trains in float32. bfloat16 changes every phase-1 number, and its speed depends on the CPU
(matrix units such as AMX), so the same configuration would give different results on different
machines; this benchmark measures what that would buy on the machine it runs on. Reports the median
step time of each variant and its speed-up over float32, and the CPU's bf16-related flags.
Writes benchmarks/results/phase1_precision.json. Run: python benchmarks/phase1_precision.py
"""

from __future__ import annotations

import argparse
import contextlib
import json
import statistics
import time
from pathlib import Path

import torch
from record import this_command, write_record

from xmodal.learn.models.vision import VisionVAE, vae_loss

REPO = Path(__file__).resolve().parents[1]
VARIANTS = {  # name -> (autocast to bfloat16, channels_last memory format)
    "float32": (False, False),
    "float32_channels_last": (False, True),
    "bfloat16": (True, False),
    "bfloat16_channels_last": (True, True),
}


def cpu_flags() -> list[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return []
    flags = next((line.split(":", 1)[1].split() for line in text.splitlines() if line.startswith("flags")), [])
    return sorted(f for f in flags if "bf16" in f or f.startswith("amx"))


def step_seconds(bf16: bool, channels_last: bool, steps: int, batch: int) -> float:
    torch.manual_seed(0)
    model = VisionVAE()
    images, targets = torch.rand(batch, 3, 96, 96), torch.rand(batch, 5)
    if channels_last:
        model = model.to(memory_format=torch.channels_last)
        images = images.contiguous(memory_format=torch.channels_last)
    optimiser = torch.optim.Adam(model.parameters(), 1e-3, fused=True)
    times = []
    for _ in range(steps + 2):  # the first two warm up the kernels
        start = time.perf_counter()
        context = torch.autocast("cpu", dtype=torch.bfloat16) if bf16 else contextlib.nullcontext()
        with context:
            loss = vae_loss(model(images), images, targets, 0.25, 0.5)["loss"]
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        times.append(time.perf_counter() - start)
    return statistics.median(times[2:])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=15)
    parser.add_argument("--batch", type=int, default=32)
    parser.add_argument("--threads", type=int, default=1, help="torch threads, as a training job uses")
    parser.add_argument("--out", type=Path, default=REPO / "benchmarks/results/phase1_precision.json")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    seconds = {name: step_seconds(*flags, args.steps, args.batch) for name, flags in VARIANTS.items()}
    result = {
        "cpu_flags": cpu_flags(),
        "threads": args.threads,
        "batch": args.batch,
        "steps": args.steps,
        "step_s": seconds,
        "speedup_over_float32": {name: seconds["float32"] / s for name, s in seconds.items()},
    }
    threads = f"{args.threads} thread" + ("s" if args.threads != 1 else "")
    about = (
        f"What mixed precision would give phase 1: one VAE training step ({args.batch} snapshots of 96 x 96, the"
        f" paper's loss, {threads}, {args.steps} steps) in float32, float32 with channels_last,"
        " bfloat16 autocast, and both; the median step time, the speed-up over float32, and the CPU's"
        " bfloat16-related flags."
    )
    record = write_record(args.out, "phase1_precision", result, about=about, command=this_command("phase1_precision"))
    print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
