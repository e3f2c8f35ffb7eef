"""Command line: `xmodal online` replays a recording through a trained phase-2 model at 10 Hz;
`xmodal import-rosbag` and `xmodal import-csv` convert a lab's logs into the raw format."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import pandas as pd

from xmodal.core.errors import InputError, disk_full_line, is_disk_full, writing


def live_rows(recognizer, args: argparse.Namespace) -> list[dict]:
    """Run the twin in real time; the recogniser consumes each sample as the simulator produces it."""
    import time

    import yaml

    from xmodal.core.channels import CHANNEL_NAMES
    from xmodal.core.seeding import generator
    from xmodal.online.recogniser import prediction_row
    from xmodal.raw.objects import load_objects
    from xmodal.sim.twin import Twin

    config = yaml.safe_load(Path(args.config).read_text())
    sim = config["simulation"]
    try:
        obj = load_objects(config["data"]["objects_file"]).get(args.object)
    except KeyError as err:
        raise InputError(f"--object {args.object}", "is not in the object set") from err
    twin = Twin(obj, sim)
    rows, start = [], time.perf_counter()
    for t, sample in twin.stream(generator(args.seed, "live", obj.id), round(args.seconds * sim["rate_hz"])):
        time.sleep(max(0.0, t - (time.perf_counter() - start)))  # the sample exists only now
        p = recognizer.push(t, dict(zip(CHANNEL_NAMES, sample)))  # the model reads its own channels of the 30
        if p is not None:
            rows.append({**prediction_row(p), "latency_s": (time.perf_counter() - start) - t})
    twin.close()
    return rows


def online(args: argparse.Namespace) -> None:
    from xmodal.ingest.signals import read_signals, validate_signals
    from xmodal.online.recogniser import Recognizer, replay
    from xmodal.raw.metadata import read_metadata

    meta = read_metadata(args.metadata)
    recognizer = Recognizer.from_files(args.model, args.scalers, meta)  # the model's own window; refuses other inputs
    if args.live:
        rows = live_rows(recognizer, args)
    else:
        if not args.recording:
            raise InputError("--recording", "is required unless --live is given")
        signals_path = Path(args.recording) / "signals.parquet"
        signals = read_signals(signals_path, meta.channel_names)
        validate_signals(signals_path, signals, float(meta.rate_hz))
        if len(signals) < recognizer.window:
            raise InputError(
                signals_path,
                f"holds {len(signals)} sample(s), fewer than the model's window of {recognizer.window}: "
                "no prediction is possible",
            )
        rows = replay(recognizer, signals, realtime=args.realtime)
    table = pd.DataFrame(rows)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with writing(out):
        table.to_parquet(out, index=False) if out.suffix == ".parquet" else table.to_csv(out, index=False)
    print(f"{len(table)} predictions at 10 Hz -> {out} ({recognizer.rejected} samples rejected)")


def import_logs(args: argparse.Namespace) -> None:
    import logging

    from xmodal.importers import import_csv, import_rosbag

    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    run = import_rosbag if args.command == "import-rosbag" else import_csv
    summary = run(args.mapping, args.recordings, args.out)
    print(f"{summary['sequences']} sequences and {summary['snapshots']} snapshots -> {summary['out']}")


def inspect(args: argparse.Namespace) -> None:
    from xmodal.importers.inspect import inspect_log

    for path in args.logs:
        table = inspect_log(path)
        print(f"{path}:")
        if "column" in table and table["column"].tolist() == [str(k) for k in range(len(table))]:
            print("(no header row: columns by index; name them in order with the mapping's column_names)")
        print(table.to_markdown(index=False, floatfmt=".3f"))


def add_import_parser(sub, name: str, logs: str) -> None:
    p = sub.add_parser(name, help=f"convert {logs} into the raw format (docs/import.md)")
    p.add_argument("--mapping", required=True, help="mapping YAML: rates, camera, box and what feeds each channel")
    p.add_argument(
        "--recordings",
        required=True,
        help=f"recordings YAML: dataset name, objects file, the {logs} per split and object",
    )
    p.add_argument(
        "--out", required=True, help="the raw dataset folder to write, e.g. data/raw/<dataset> (replaced as a whole)"
    )
    p.set_defaults(run=import_logs)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="xmodal", description="xmodal command line")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("online", help="replay a recording through a trained model at 10 Hz")
    p.add_argument("--model", required=True, help="phase-2 model.pt (it records its window, channels and scalers)")
    p.add_argument("--recording", help="a recording folder in the raw format (replay)")
    p.add_argument("--live", action="store_true", help="run the twin in real time instead of replaying a recording")
    p.add_argument("--object", default="cylinder_wood", help="--live: object id in the box")
    p.add_argument("--seconds", type=float, default=10.0, help="--live: how long to swing the box")
    p.add_argument("--seed", type=int, default=0, help="--live: seed of the twin's motion and noise")
    p.add_argument("--config", default="config/config.yaml", help="--live: config with the simulation settings")
    p.add_argument("--metadata", required=True, help="the dataset's dataset.yaml")
    p.add_argument("--scalers", required=True, help="scalers.json of the training split")
    p.add_argument(
        "--realtime", action="store_true", help="replay at the recording's own rate instead of as fast as possible"
    )
    p.add_argument("--out", required=True, help="predictions, .csv or .parquet")
    p.set_defaults(run=online)
    p = sub.add_parser("inspect", help="list a bag's topics (or a CSV log's columns): types, counts, rates, spans")
    p.add_argument("logs", nargs="+", help="ROS 1 .bag files, ROS 2 bag folders or files, .csv logs")
    p.set_defaults(run=inspect)
    add_import_parser(sub, "import-rosbag", "ROS 1 / ROS 2 bags")
    add_import_parser(sub, "import-csv", "CSV logs")
    args = parser.parse_args(argv)
    try:
        args.run(args)
        sys.stdout.flush()  # here, not at exit, so that a closed pipe is caught below
    except InputError as err:
        print(f"xmodal: bad input: {err}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # the reader stopped early (`xmodal inspect LOG | head`): no traceback
        # Python flushes stdout again at exit: point it at devnull so that flush cannot fail too
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, as a shell command cut off by its reader ends
    except OSError as err:
        if not is_disk_full(err):
            raise
        print(f"xmodal: {disk_full_line(err)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
