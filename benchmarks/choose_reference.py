"""How config/config.yaml's GRU reference was sized: a few sizes and learning rates, judged on the
validation split only (the test numbers are never read), at the paper's data size.

    python benchmarks/choose_reference.py [--epochs 40] [--seeds 0] [--loss-balance chance]
        [--out benchmarks/results/choose_reference.json]

Needs the default run's windows and scalers (data/processed/twin). Writes, per setting and seed, the
best validation score (the training loss on the validation sequences: under a loss balance, its
chance-scaled form, so that 1 means no better than a constant and settings compare on every target),
its epoch, each target's chance-scaled validation loss there, and the paper's prediction error on
the validation sequences at that epoch.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import pandas as pd
import yaml

from xmodal.learn.experiments import resolve
from xmodal.learn.haptic import seed_outputs, train_haptic
from xmodal.raw.metadata import read_metadata

ROOT = Path(__file__).resolve().parents[1]
CANDIDATES = [(32, 0.003), (64, 0.003), (64, 0.001), (128, 0.001)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--epochs", type=int, default=40)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--loss-balance", choices=["none", "chance", "uncertainty"], default=None)
    parser.add_argument("--out", default=str(ROOT / "benchmarks/results/choose_reference.json"))
    args = parser.parse_args()
    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    exp = resolve(config, config["reproduce"])
    windows_dir = ROOT / f"data/processed/{config['dataset']}/windows/{exp['windows_key']}"
    windows = {s: str(windows_dir / f"{s}.npz") for s in ("train", "test")}
    meta = read_metadata(ROOT / f"data/raw/{config['dataset']}/dataset.yaml")
    results = []
    for units, lr in CANDIDATES:
        settings = {**exp["runs"]["gru_none"], "units": units, "lr": lr, "epochs": args.epochs, "patience": None}
        if args.loss_balance is not None:
            settings["loss_balance"] = args.loss_balance
        with tempfile.TemporaryDirectory() as tmp:
            outs = [seed_outputs(tmp, seed) for seed in args.seeds]
            train_haptic(
                windows,
                [None] * len(args.seeds),
                "gru_none",
                meta,
                {**settings, "threads": 1},
                args.seeds,
                outs,
                window=exp["windows"],
                scalers=ROOT / f"data/processed/{config['dataset']}/scalers.json",
                checkpoint=Path(tmp) / "checkpoint.pt",
            )
            for seed, out in zip(args.seeds, outs):
                history = pd.read_csv(out["history"])
                best = history.loc[history["val_score"].idxmin()]
                results.append(
                    {
                        "units": units,
                        "lr": lr,
                        "seed": seed,
                        "best_epoch": int(best["epoch"]),
                        "best_val_loss": float(best["val_score"]),
                        "val_prediction_at_best": float(best["val_prediction"]),
                        **{
                            f"{c}_at_best": float(best[c])
                            for c in ("val_position", "val_orientation", "val_shape")
                            if c in best
                        },
                    }
                )
                print(json.dumps(results[-1]), flush=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    balance = args.loss_balance or exp["runs"]["gru_none"]["loss_balance"]
    Path(args.out).write_text(
        json.dumps({"epochs": args.epochs, "loss_balance": balance, "results": results}, indent=2)
    )


if __name__ == "__main__":
    main()
