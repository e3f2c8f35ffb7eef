"""Per-prediction latency of online recognition on one core: the window model plus both filters.

Times `Recognizer.push` on the samples that emit a prediction (10 Hz) and on the ones that do not.
Uses a trained model and a real recording when given, otherwise a fresh model on synthetic data.
Writes benchmarks/results/online_latency.json. Goal: p99 <= 2 ms per prediction (budget 100 ms).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np
import torch
from record import this_command, write_record

from xmodal.core.channels import CHANNEL_NAMES
from xmodal.learn.haptic import load_haptic
from xmodal.learn.models.haptic import HapticLSTM
from xmodal.online.recogniser import Recognizer
from xmodal.raw.format import dataset_metadata
from xmodal.raw.metadata import parse_metadata

REPO = Path(__file__).resolve().parents[1]
SHAPES = {"prism": 0.2, "cylinder": 0.35, "large_sphere": 0.5, "medium_sphere": 0.65, "small_sphere": 0.8}
CAMERA = {"model": "pinhole", "width_px": 96, "height_px": 96, "fovy_deg": 30.0, "height_mm": 250.0}
META = parse_metadata(dataset_metadata("benchmark", "simulate", 50, 10, [], SHAPES, [87.4, 107.4, 57.4], CAMERA))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", help="phase-2 model.pt (default: an untrained model of the same size)")
    parser.add_argument("--samples", type=int, default=20_000)
    parser.add_argument(
        "--window", type=int, default=250, help="window of the untrained model (a model file brings its own)"
    )
    parser.add_argument("--out", default=str(REPO / "benchmarks/results/online_latency.json"))
    args = parser.parse_args()
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    torch.set_num_threads(1)
    if args.model:
        model, info = load_haptic(args.model)
        window = info.window_length
    else:
        model, window = HapticLSTM().eval(), args.window
    rng = np.random.default_rng(0)
    stream = rng.normal(0, 1, (args.samples, len(CHANNEL_NAMES))).cumsum(0) * 0.05
    scalers = {
        "low": 0.2,
        "high": 0.8,
        "channels": {
            c: {"min": float(stream[:, i].min()), "max": float(stream[:, i].max())} for i, c in enumerate(CHANNEL_NAMES)
        },
    }
    rec = Recognizer(model, scalers, META, window)
    emitting, quiet = [], []
    for k, sample in enumerate(stream):
        start = time.perf_counter()
        out = rec.push(k / 50, sample)
        elapsed = (time.perf_counter() - start) * 1e3
        (emitting if out is not None else quiet).append(elapsed)
    summary = {
        "cores": 1,
        "window": window,
        "model": args.model or "untrained",
        "predictions": len(emitting),
        "prediction_ms_p50": float(np.percentile(emitting, 50)),
        "prediction_ms_p99": float(np.percentile(emitting, 99)),
        "sample_ms_p50": float(np.percentile(quiet, 50)),
        "sample_ms_p99": float(np.percentile(quiet, 99)),
        "goal_p99_ms": 2.0,
        "budget_ms": 100.0,
    }
    which = f"the model {args.model}" if args.model else "an untrained model"
    about = (
        "Per-prediction latency of online recognition on one core: Recognizer.push (the window model, the low-pass"
        f" filter and the tracker) on {args.samples:,} synthetic samples at 50 Hz, timed on the samples that emit a"
        f" 10 Hz prediction and on the others; here with {which}."
    )
    record = write_record(args.out, "online_latency", summary, about=about, command=this_command("online_latency"))
    print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
