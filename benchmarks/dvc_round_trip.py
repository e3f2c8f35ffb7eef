"""Wall time of sharing a raw dataset through DVC: add, push, then pull into an empty cache and workspace.

Copies the dataset into a scratch git + DVC repository (data/raw is only read), pushes it to a
local-folder remote and to an S3 server (moto) started on loopback, and checks that the pulled
tree has the same checksums. Writes benchmarks/results/dvc_round_trip.json.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import logging
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from record import this_command, write_record

REPO = Path(__file__).resolve().parents[1]
DVC = [sys.executable, "-m", "dvc"]
S3_ENV = {"AWS_ACCESS_KEY_ID": "bench", "AWS_SECRET_ACCESS_KEY": "bench", "AWS_DEFAULT_REGION": "us-east-1"}


def run(cmd: list[str], cwd: Path, env: dict | None = None) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, cwd=cwd, check=True, capture_output=True, env={**os.environ, **(env or {})})
    return time.perf_counter() - start


def digest(root: Path) -> str:
    h = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        h.update(str(path.relative_to(root)).encode() + path.read_bytes())
    return h.hexdigest()


def round_trip(dataset: Path, scratch: Path, remote: list[list[str]], env: dict) -> dict:
    repo = scratch / "repo"
    repo.mkdir()
    run(["git", "init", "-q"], repo)
    run([*DVC, "init", "-q"], repo)
    run([*DVC, "config", "core.analytics", "false"], repo)
    target = repo / "data/raw" / dataset.name
    shutil.copytree(dataset, target)
    before = digest(target)
    times = {"add_s": run([*DVC, "add", str(target.relative_to(repo))], repo)}
    for command in remote:
        run([*DVC, *command], repo)
    times["push_s"] = run([*DVC, "push"], repo, env)
    shutil.rmtree(repo / ".dvc/cache")
    shutil.rmtree(target)
    times["pull_s"] = run([*DVC, "pull"], repo, env)
    assert digest(target) == before, "pulled data differ from what was pushed"
    return {k: round(v, 2) for k, v in times.items()}


def s3_round_trip(dataset: Path, scratch: Path) -> dict:
    import boto3
    from moto.server import ThreadedMotoServer

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    logging.getLogger("werkzeug").setLevel(logging.ERROR)  # one line per request otherwise
    server = ThreadedMotoServer(ip_address="127.0.0.1", port=port, verbose=False)
    server.start()
    try:
        endpoint = f"http://127.0.0.1:{port}"
        boto3.client(
            "s3",
            endpoint_url=endpoint,
            aws_access_key_id="bench",
            aws_secret_access_key="bench",
            region_name="us-east-1",
        ).create_bucket(Bucket="bench")
        remote = [
            ["remote", "add", "-d", "s3", "s3://bench/store"],
            ["remote", "modify", "s3", "endpointurl", endpoint],
        ]
        return round_trip(dataset, scratch, remote, S3_ENV)
    finally:
        server.stop()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default=str(REPO / "data/raw/twin"), help="a raw dataset folder")
    parser.add_argument("--out", default=str(REPO / "benchmarks/results/dvc_round_trip.json"))
    args = parser.parse_args()
    dataset = Path(args.dataset)
    files = [p for p in dataset.rglob("*") if p.is_file()]
    result = {
        "dataset": str(dataset),
        "files": len(files),
        "megabytes": round(sum(p.stat().st_size for p in files) / 1e6, 1),
    }
    with tempfile.TemporaryDirectory() as scratch:
        (Path(scratch) / "local").mkdir()
        result["local_folder"] = round_trip(
            dataset, Path(scratch) / "local", [["remote", "add", "-d", "store", f"{scratch}/remote"]], {}
        )
        (Path(scratch) / "s3").mkdir()
        result["s3_moto_loopback"] = s3_round_trip(dataset, Path(scratch) / "s3")
    shown = dataset.resolve().relative_to(REPO) if dataset.resolve().is_relative_to(REPO) else dataset
    about = (
        "Wall time of sharing a raw dataset through DVC (add, push, then pull into an empty cache and workspace) to"
        " a local-folder remote and to an S3 server (moto) on loopback, the pulled tree checked against the"
        f" checksums; here {shown}."
    )
    record = write_record(args.out, "dvc_round_trip", result, about=about, command=this_command("dvc_round_trip"))
    print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
