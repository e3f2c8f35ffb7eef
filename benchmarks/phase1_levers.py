"""What each float32 lever buys phase 1, alone and in one run: one VAE training step (a batch of
snapshots, 96 x 96, the paper's loss, fused Adam, deterministic mode, as `learn.vision` trains) as
it is, with deterministic mode's NaN fill of new tensors (which the jobs ran with before), with
Adam's unfused update (as before the fused one), with the channels_last memory format, compiled
with `torch.compile` (inductor), and both.

For each: the median step time, its speed-up, the FLOP rate (convolution and matmul FLOPs of forward
and backward, counted by torch's FlopCounterMode) as a fraction of this machine's measured one-thread
matmul ceiling, and whether the lever changes the numbers (the largest weight difference after the
measured steps from the same start, against the step as it is: 0 means the same bits). Run under the
workflow's CPU code-path pins, as `make benchmark` does, to time the kernels the jobs use:

    python benchmarks/phase1_levers.py [--steps 30] [--batch 32] [--out benchmarks/new/phase1_levers.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path
from typing import NamedTuple

import torch
from record import this_command, write_record
from torch.utils.flop_counter import FlopCounterMode

from xmodal.learn.loop import configure_torch
from xmodal.learn.models.vision import VisionVAE, vae_loss

REPO = Path(__file__).resolve().parents[1]


class Levers(NamedTuple):
    channels_last: bool = False
    compiled: bool = False  # torch.compile (inductor)
    nan_fill: bool = False  # deterministic mode's NaN fill of new tensors
    fused_adam: bool = True


VARIANTS = {
    "as_trained": Levers(),
    "nan_fill": Levers(nan_fill=True),
    "unfused_adam": Levers(fused_adam=False),
    "channels_last": Levers(channels_last=True),
    "compiled": Levers(compiled=True),
    "compiled_channels_last": Levers(channels_last=True, compiled=True),
}
WARMUP = 3  # steps before timing: kernel choice, and compilation for the compiled variants


def matmul_ceiling_gflops(n: int = 2048, repeats: int = 5) -> float:
    a, b = torch.rand(n, n), torch.rand(n, n)
    a @ b
    start = time.perf_counter()
    for _ in range(repeats):
        a @ b
    return 2 * n**3 * repeats / (time.perf_counter() - start) / 1e9


def batch(size: int) -> tuple[torch.Tensor, torch.Tensor]:
    generator = torch.Generator().manual_seed(0)
    return torch.rand(size, 3, 96, 96, generator=generator), torch.rand(size, 5, generator=generator) * 0.6 + 0.2


def step_flops(size: int) -> float:
    """Convolution and matmul FLOPs of one training step (forward and backward)."""
    torch.manual_seed(0)
    model = VisionVAE()
    images, targets = batch(size)
    with FlopCounterMode(display=False) as counter:
        vae_loss(model(images, sample=False), images, targets, 0.25, 0.5)["loss"].backward()
    return float(counter.get_total_flops())


def prepare_variant(levers: Levers, size: int):
    """A function that runs one training step of this variant from the same start, and its model."""
    configure_torch(0, threads=1)  # as a training job runs
    model = VisionVAE()
    images, targets = batch(size)
    if levers.channels_last:
        model = model.to(memory_format=torch.channels_last)
        images = images.contiguous(memory_format=torch.channels_last)
    forward = torch.compile(model) if levers.compiled else model
    optimiser = torch.optim.Adam(model.parameters(), 1e-3, fused=levers.fused_adam)

    def step() -> None:
        # sample=False: the reparameterisation's noise would differ between variants' streams
        loss = vae_loss(forward(images, sample=False), images, targets, 0.25, 0.5)["loss"]
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()

    return step, model


def time_variants(names: list[str], steps: int, size: int) -> tuple[dict, dict]:
    """Median seconds per step of each variant and its weights after WARMUP + steps steps. The
    variants take turns, one step each per round, so that a slower spell of a shared machine falls
    on all of them alike."""
    prepared = {name: prepare_variant(VARIANTS[name], size) for name in names}
    times: dict[str, list[float]] = {name: [] for name in names}
    for round_ in range(WARMUP + steps):
        for name, (step, _) in prepared.items():
            torch.utils.deterministic.fill_uninitialized_memory = VARIANTS[name].nan_fill
            start = time.perf_counter()
            step()
            if round_ >= WARMUP:
                times[name].append(time.perf_counter() - start)
    torch.utils.deterministic.fill_uninitialized_memory = False  # as the jobs run
    seconds = {name: statistics.median(times[name]) for name in names}
    weights = {
        name: [p.detach().contiguous().clone() for p in model.parameters()] for name, (_, model) in prepared.items()
    }
    return seconds, weights


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--batch", type=int, default=32)
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--out", type=Path, default=REPO / "benchmarks/new/phase1_levers.json")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    ceiling = matmul_ceiling_gflops()
    flops = step_flops(args.batch)
    seconds, weights = time_variants(args.variants, args.steps, args.batch)
    for name in args.variants:
        print(f"{name:24s} {seconds[name]:.4f} s/step", flush=True)
    base = args.variants[0]
    result = {
        "threads": 1,
        "batch": args.batch,
        "steps": args.steps,
        "matmul_ceiling_gflops": round(ceiling, 1),
        "step_gflop": round(flops / 1e9, 3),
        "variants": [
            {
                "name": name,
                "step_s": round(seconds[name], 5),
                "speedup": round(seconds[base] / seconds[name], 3),
                "gflops": round(flops / seconds[name] / 1e9, 1),
                "fraction_of_ceiling": round(flops / seconds[name] / 1e9 / ceiling, 3),
                "max_weight_difference": float(
                    max((a - b).abs().max() for a, b in zip(weights[name], weights[base], strict=True))
                ),
            }
            for name in args.variants
        ],
    }
    about = (
        f"What each float32 lever buys phase 1: one VAE training step ({args.batch} snapshots of 96 x 96, the"
        " paper's loss, fused Adam, deterministic mode, one thread) as trained and with each of "
        + ", ".join(name for name in args.variants if name != base)
        + ", the variants taking turns; the median step time, the FLOP rate against the one-thread matmul ceiling"
        f" measured in the same run, and the largest weight difference from {base}'s step."
    )
    record = write_record(args.out, "phase1_levers", result, about=about, command=this_command("phase1_levers", argv))
    print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
