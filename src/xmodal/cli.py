"""Command line: `xmodal online` replays a recording through a trained phase-2 model at 10 Hz."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from xmodal.errors import InputError


def online(args: argparse.Namespace) -> None:
    from xmodal.ingest import load_scalers, read_signals, validate_signals
    from xmodal.online import Recognizer, load_haptic, replay
    from xmodal.rawformat import read_metadata

    meta = read_metadata(args.metadata)
    signals_path = Path(args.recording) / "signals.parquet"
    signals = read_signals(signals_path)
    validate_signals(signals_path, signals, float(meta["rate_hz"]))
    recognizer = Recognizer(load_haptic(args.model), load_scalers(args.scalers), meta, args.window, float(meta["rate_hz"]))
    rows = replay(recognizer, signals, realtime=args.realtime)
    table = pd.DataFrame(rows)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    table.to_parquet(out, index=False) if out.suffix == ".parquet" else table.to_csv(out, index=False)
    print(f"{len(table)} predictions at 10 Hz -> {out} ({recognizer.rejected} samples rejected)")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="xmodal", description="xmodal command line")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("online", help="replay a recording through a trained model at 10 Hz")
    p.add_argument("--model", required=True, help="phase-2 model.pt")
    p.add_argument("--recording", required=True, help="a recording folder in the raw format")
    p.add_argument("--metadata", required=True, help="the dataset's dataset.yaml")
    p.add_argument("--scalers", required=True, help="scalers.json of the training split")
    p.add_argument("--window", type=int, default=250, help="window length the model was trained on (steps)")
    p.add_argument("--realtime", action="store_true", help="replay at the recording's own rate instead of as fast as possible")
    p.add_argument("--out", required=True, help="predictions, .csv or .parquet")
    p.set_defaults(run=online)
    args = parser.parse_args(argv)
    try:
        args.run(args)
    except InputError as err:
        print(f"xmodal: bad input: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
