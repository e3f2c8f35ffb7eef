"""What one training step of the GRU reference costs per setting: the cost side of its sizing
(docs/methods.md, the references).

    python benchmarks/gru_step_cost.py [--settings 64:5:0 32:5:128 32:10:128 32:10:128:1] [--steps 25]

A setting is units:patch_steps:step_encoder[:summary_readout] (step_encoder 0: no encoder;
summary_readout 0 or 1, default 0). Each step is a forward pass, the loss
on both heads, backward and an Adam update on one batch of 64 paper-scale windows (250 steps × 30
channels), on one thread; the median over the steps after 5 warm-up steps. Writes
benchmarks/results/gru_step_cost.json.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import torch
from record import write_record

from xmodal.learn.models.reference import GRUReference

ROOT = Path(__file__).resolve().parents[1]
SHAPES = [0.2, 0.35, 0.5, 0.65, 0.8]
WARM_UP = 5


def step_ms(units: int, patch_steps: int, encoder: int | None, summary: bool, steps: int) -> float:
    torch.manual_seed(0)
    model = GRUReference(30, units, 15, SHAPES, patch_steps, encoder, summary)
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-3)
    x = torch.randn(64, 250, 30)
    times = []
    for _ in range(WARM_UP + steps):
        start = time.perf_counter()
        out = model(x)
        loss = out["prediction"].square().mean() + out["shape_logits"].square().mean()
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        times.append(time.perf_counter() - start)
    return 1000 * statistics.median(times[WARM_UP:])


ABOUT = (
    "What one training step of the GRU reference costs per setting (units, patch steps, step encoder): forward,"
    " the loss on both heads, backward and an Adam update on one batch of 64 paper-scale windows (250 steps x 30"
    " channels), one thread, the median over the steps after 5 warm-up steps."
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--settings", nargs="+", default=["64:5:0", "32:5:128", "32:10:128"])
    parser.add_argument("--steps", type=int, default=25)
    parser.add_argument("--out", default=str(ROOT / "benchmarks/results/gru_step_cost.json"))
    parser.add_argument("--about", default=ABOUT, help="what the run is for (default: what the benchmark measures)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    rows = []
    for setting in args.settings:
        units, patch, encoder, *summary = (int(v) for v in setting.split(":"))
        readout = bool(summary and summary[0])
        rows.append(
            {
                "units": units,
                "patch_steps": patch,
                "step_encoder": encoder or None,
                "summary_readout": readout,
                "ms_per_step": round(step_ms(units, patch, encoder or None, readout, args.steps), 1),
            }
        )
        print(json.dumps(rows[-1]), flush=True)
    numbers = {"batch": [64, 250, 30], "threads": 1, "results": rows}
    command = f"python benchmarks/gru_step_cost.py --settings {' '.join(args.settings)} --steps {args.steps}"
    write_record(args.out, "gru_step_cost", numbers, about=args.about, command=command)


if __name__ == "__main__":
    main()
