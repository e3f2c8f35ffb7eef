"""How config/config.yaml's GRU reference was sized: a few sizes and learning rates, judged on the
validation split only (the test numbers are never read), at the paper's data size.

    python benchmarks/choose_reference.py [--epochs 100] [--patience 25] [--seeds 0 1 2]
        [--loss-balance chance] [--candidates 32:0.003 64:0.001:5 32:0.003:10:128:1:0.3] [--lstm]
        [--out benchmarks/results/choose_reference.json]

Needs the default run's windows and scalers (data/processed/twin). Writes, per setting and seed, the
best validation score (the training loss on the validation sequences: under a loss balance, its
chance-scaled form, so that 1 means no better than a constant and settings compare on every target),
its epoch, each target's chance-scaled validation loss there, and the selected model's errors on the
validation sequences in the paper's units (position mm, orientation deg, shape accuracy). --lstm
adds the paper's LSTM from scratch (the reproduction's `none` run, its own settings) as the row the
reference is held against. The two cores can share the candidates: one process per --candidates.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import pandas as pd
import yaml
from record import write_record

from xmodal.core import targets as tg
from xmodal.datasets.splits import validation_sequences
from xmodal.learn.experiments import resolve
from xmodal.learn.haptic import seed_outputs, train_haptic
from xmodal.learn.metrics import recognition_metrics
from xmodal.learn.settings import GRU_BEFORE
from xmodal.raw.metadata import read_metadata

ROOT = Path(__file__).resolve().parents[1]
# units:lr[:patch_steps[:step_encoder[:summary_readout (0 | 1)[:dropout]]]]
CANDIDATES = ["32:0.003", "64:0.003", "64:0.001", "128:0.001"]
# how each optional field of a candidate is read, in the order they come
CANDIDATE_FIELDS = {
    "patch_steps": int,
    "step_encoder": lambda v: int(v) or None,
    "summary_readout": lambda v: bool(int(v)),
    "dropout": float,
}
TERMS = ("val_position", "val_orientation", "val_shape")  # each target's chance-scaled validation loss


def validation_metrics(predictions: Path, per_object: int, seed: int, meta) -> dict:
    """The selected model's errors on the sequences its seed held out for validation."""
    train = pd.read_parquet(predictions).query("split == 'train'")
    val = validation_sequences(train["recording"].to_numpy(), train["object"].to_numpy(), per_object, seed)
    true = train[[f"true_{c}" for c in tg.TARGETS]].to_numpy()[val]
    pred = train[[f"pred_{c}" for c in tg.TARGETS]].to_numpy()[val]
    found = recognition_metrics(true, pred, train["object"].to_numpy()[val], meta)
    return {f"val_{k}": v for k, v in found.items() if k != "shape_correct"}


def train_setting(run: str, settings: dict, seeds: list[int], exp: dict, config: dict, meta) -> list[dict]:
    """One setting's seeds, trained as the pipeline trains them; each seed's validation record."""
    data = ROOT / f"data/processed/{config['dataset']}"
    windows = {s: str(data / f"windows/{exp['windows_key']}/{s}.npz") for s in ("train", "test")}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        outs = [seed_outputs(tmp, seed) for seed in seeds]
        train_haptic(
            windows,
            [None] * len(seeds),
            run,
            meta,
            {**settings, "threads": 1},
            seeds,
            outs,
            window=exp["windows"],
            scalers=data / "scalers.json",
            checkpoint=Path(tmp) / "checkpoint.pt",
        )
        for seed, out in zip(seeds, outs):
            history = pd.read_csv(out["history"])
            best = history.loc[history["val_score"].idxmin()]
            rows.append(
                {
                    "run": run,
                    "units": settings.get("units", settings.get("hidden")),
                    "patch_steps": settings.get("patch_steps"),
                    "step_encoder": settings.get("step_encoder"),
                    "summary_readout": settings.get("summary_readout"),
                    "dropout": settings.get("dropout"),
                    "lr": settings["lr"],
                    "loss_balance": settings["loss_balance"],
                    "seed": seed,
                    "best_epoch": int(best["epoch"]),
                    "epochs_run": int(history["epoch"].max()),
                    "best_val_loss": float(best["val_score"]),
                    **{f"{c}_at_best": float(best[c]) for c in TERMS if c in best},
                    **validation_metrics(out["predictions"], settings["val_sequences_per_object"], seed, meta),
                }
            )
            print(json.dumps(rows[-1]), flush=True)
    return rows


ABOUT = (
    "The GRU reference sized on the validation split (test numbers never read): per candidate setting and seed,"
    " the best validation score, its epoch, each target's chance-scaled validation loss there, and the selected"
    " model's validation errors in the paper's units."
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--epochs", type=int, default=100, help="the LSTM's budget by default")
    parser.add_argument("--patience", type=int, default=None, help="default: none (the whole budget)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--loss-balance", choices=["none", "chance", "uncertainty"], default=None)
    parser.add_argument(
        "--candidates",
        nargs="*",
        default=CANDIDATES,
        help="units:lr[:patch_steps[:step_encoder[:summary_readout[:dropout]]]] of the GRU (a field left out:"
        " the GRU before that option, i.e. 1 step per input, no encoder, no summary, no dropout; step_encoder 0:"
        " none; summary_readout 0 or 1)",
    )
    parser.add_argument("--lstm", action="store_true", help="add the reproduction's LSTM from scratch")
    parser.add_argument("--out", default=str(ROOT / "benchmarks/results/choose_reference.json"))
    parser.add_argument("--about", default=ABOUT, help="what the run is for (default: what the benchmark measures)")
    args = parser.parse_args()
    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    exp = resolve(config, config["reproduce"])
    meta = read_metadata(ROOT / f"data/raw/{config['dataset']}/dataset.yaml")
    budget = {"epochs": args.epochs, "patience": args.patience}
    results = []
    if args.lstm:
        results += train_setting("none", {**exp["runs"]["none"], **budget}, args.seeds, exp, config, meta)
    for candidate in args.candidates:
        units, lr, *more = candidate.split(":")
        # a field left out means the GRU before that option (GRU_BEFORE), whatever the config says, so
        # that a recorded command trains what its rows describe
        given = dict(zip(CANDIDATE_FIELDS, more))
        settings = {
            **exp["runs"]["gru_none"],
            **GRU_BEFORE,
            **{name: CANDIDATE_FIELDS[name](value) for name, value in given.items()},
            "units": int(units),
            "lr": float(lr),
            **budget,
        }
        if args.loss_balance is not None:
            settings["loss_balance"] = args.loss_balance
        results += train_setting("gru_none", settings, args.seeds, exp, config, meta)
    command = (
        "python benchmarks/choose_reference.py "
        + " ".join(
            f"--{k.replace('_', '-')} {' '.join(map(str, v)) if isinstance(v, list) else v}"
            for k, v in vars(args).items()
            if k not in ("out", "lstm", "about") and v is not None
        )
        + (" --lstm" if args.lstm else "")
    )
    numbers = {"epochs": args.epochs, "patience": args.patience, "results": results}
    write_record(args.out, "choose_reference", numbers, about=args.about, command=command)  # numpy scalars as numbers


if __name__ == "__main__":
    main()
