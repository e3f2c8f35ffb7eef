"""One phase-2 training epoch at paper scale: xmodal's recurrence against a plain PyTorch loop,
and per model when K models train as one stack.

Same model, data, batch size and optimiser; only the implementation of the forward/backward pass
differs (`HapticLSTM.forward` with its hand-written BPTT vs `HapticLSTM.forward_reference`), and
`StackedHapticLSTM` runs --stack models per batch (each with its own batch, as in training), in
deterministic mode as the jobs run, without and with deterministic mode's NaN fill of new tensors
(which the jobs ran with before). Also reports the achieved FLOP rate as a fraction of this
machine's measured matmul ceiling.
Writes benchmarks/results/phase2_epoch.json. Run: python benchmarks/phase2_epoch.py
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch
from record import this_command, write_record

from xmodal.learn.loop import configure_torch
from xmodal.learn.models.haptic import HapticLSTM, StackedHapticLSTM
from xmodal.learn.models.outputs import prediction_error

REPO = Path(__file__).resolve().parents[1]


def matmul_ceiling_gflops(threads: int, n: int = 2048, repeats: int = 5) -> float:
    torch.set_num_threads(threads)
    a, b = torch.rand(n, n), torch.rand(n, n)
    a @ b
    start = time.perf_counter()
    for _ in range(repeats):
        a @ b
    return 2 * n**3 * repeats / (time.perf_counter() - start) / 1e9


def epoch_flops(windows: int, steps: int, channels: int, encoder_hidden: int, hidden: int) -> float:
    """Matmul FLOPs of one training epoch (forward x 3 for forward + backward)."""
    per_step = channels * encoder_hidden + encoder_hidden * hidden + hidden * 4 * hidden * 2
    return 3 * 2 * windows * steps * per_step


def time_epoch(model, forward, x, y, batch_size, repeats) -> float:
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-3)
    times = []
    for _ in range(repeats + 1):  # the first epoch warms up
        start = time.perf_counter()
        for i in range(0, len(x), batch_size):
            loss = prediction_error(forward(x[i : i + batch_size])["prediction"], y[i : i + batch_size])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
        times.append(time.perf_counter() - start)
    return min(times[1:])


def time_stacked_epochs(k: int, x, y, batch_size, repeats) -> dict[bool, float]:
    """Seconds per epoch of K models, each drawing its own shuffled batches, without (False) and
    with (True) the NaN fill of new tensors. The two take turns, epoch by epoch, on the same stack
    (the fill changes no number), so that a slower spell of a shared machine falls on both alike."""
    models = [HapticLSTM() for _ in range(k)]
    for model in models:
        model.set_input_scaling(x)
    stack = StackedHapticLSTM([m.state_dict() for m in models])
    optimizer = torch.optim.Adam(stack.parameters(), lr=1e-3)
    times: dict[bool, list[float]] = {False: [], True: []}
    for epoch in range(2 * (repeats + 1)):  # the first epoch of each warms up
        nan_fill = bool(epoch % 2)
        torch.utils.deterministic.fill_uninitialized_memory = nan_fill
        order = torch.stack([torch.randperm(len(x)) for _ in range(k)])
        start = time.perf_counter()
        for batch in order.split(batch_size, dim=1):
            loss = prediction_error(stack(x[batch])["prediction"], y[batch]).sum()
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
        times[nan_fill].append(time.perf_counter() - start)
    torch.utils.deterministic.fill_uninitialized_memory = False
    return {fill: min(seconds[1:]) for fill, seconds in times.items()}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--windows", type=int, default=1152)
    parser.add_argument("--steps", type=int, default=250)
    parser.add_argument("--batch-size", type=int, default=64)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--stack", type=int, default=10, help="models per stack")
    parser.add_argument("--out", default=str(REPO / "benchmarks/results/phase2_epoch.json"))
    args = parser.parse_args(argv)
    ceiling = matmul_ceiling_gflops(args.threads)
    configure_torch(0, args.threads)  # as a training job runs: deterministic, flushed denormals
    x = torch.rand(args.windows, args.steps, 30) * 0.6 + 0.2
    y = torch.rand(args.windows, 5) * 0.6 + 0.2
    results = {}
    for name in ("reference", "xmodal"):
        model = HapticLSTM()
        model.set_input_scaling(x)
        forward = model.forward_reference if name == "reference" else model.forward
        results[name] = time_epoch(model, forward, x, y, args.batch_size, args.repeats)
        print(f"{name:9s} {results[name]:.3f} s/epoch", flush=True)
    stacked = time_stacked_epochs(args.stack, x, y, args.batch_size, args.repeats)
    results["stacked"], results["stacked_nan_fill"] = stacked[False] / args.stack, stacked[True] / args.stack
    print(f"stacked   {results['stacked']:.3f} s/epoch per model ({args.stack} models)", flush=True)
    print(f"  with the NaN fill {results['stacked_nan_fill']:.3f} s/epoch per model", flush=True)
    flops = epoch_flops(args.windows, args.steps, 30, 128, 15)
    summary = {
        "threads": args.threads,
        "windows": args.windows,
        "steps": args.steps,
        "batch_size": args.batch_size,
        "reference_s_per_epoch": results["reference"],
        "xmodal_s_per_epoch": results["xmodal"],
        "speedup": results["reference"] / results["xmodal"],
        "goal_speedup": 1.5,
        "epoch_gflop": flops / 1e9,
        "matmul_ceiling_gflops": ceiling,
        "xmodal_fraction_of_ceiling": flops / results["xmodal"] / 1e9 / ceiling,
        "stack": args.stack,
        "stacked_s_per_epoch_per_model": results["stacked"],
        "stacked_speedup_per_model": results["xmodal"] / results["stacked"],
        "stacked_fraction_of_ceiling": flops / results["stacked"] / 1e9 / ceiling,
        "stacked_nan_fill_s_per_epoch_per_model": results["stacked_nan_fill"],
        "nan_fill_cost": results["stacked_nan_fill"] / results["stacked"],
    }
    threads = f"{args.threads} thread" + ("s" if args.threads != 1 else "")
    about = (
        f"One phase-2 training epoch at paper scale ({args.windows:,} windows x {args.steps} steps, batch"
        f" {args.batch_size}, {threads}, deterministic mode): xmodal's hand-written recurrence against"
        f" a plain PyTorch loop, and per model when {args.stack} models train as one stack, without and with"
        " deterministic mode's NaN fill of new tensors; FLOP rates against the matmul ceiling measured in the same"
        " run."
    )
    record = write_record(args.out, "phase2_epoch", summary, about=about, command=this_command("phase2_epoch", argv))
    print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
