"""Sharing data and models with DVC: remote round trips, and clone -> pull -> nothing recomputed."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from helpers.workflow import REPO, planned_jobs, snakemake, tree_digest

DVC = [sys.executable, "-m", "dvc"]
GIT = ["git", "-c", "user.name=xmodal-test", "-c", "user.email=test@xmodal.invalid", "-c", "init.defaultBranch=main"]
RECOMPUTE = {
    "describe_dataset",
    "simulate_sequences",
    "simulate_snapshots",
    "ingest_sequences",
    "fit_scalers",
    "label_frames",
    "label_snapshots",
    "make_windows",
    "build_snapshot_set",
    "train_vision",
    "transfer_latent",
    "train_haptic",
}


def run(cmd: list[str], cwd: Path, env: dict | None = None) -> str:
    result = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env={**os.environ, **(env or {})})
    assert result.returncode == 0, f"{' '.join(cmd)} failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    return result.stdout


def init_repo(root: Path) -> Path:
    root.mkdir(parents=True, exist_ok=True)
    run([*GIT, "init", "-q"], root)
    run([*DVC, "init", "-q"], root)
    run([*DVC, "config", "core.analytics", "false"], root)
    return root


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.fixture
def local_remote(tmp_path):
    """A DVC remote in a plain folder: what a lab gets with a shared drive."""
    return [["remote", "add", "-d", "store", str(tmp_path / "remote")]], {}


@pytest.fixture
def s3_remote():
    """An S3-compatible server (moto) on loopback, stopped when the test ends."""
    import boto3
    from moto.server import ThreadedMotoServer

    port = free_port()
    server = ThreadedMotoServer(ip_address="127.0.0.1", port=port, verbose=False)
    server.start()
    endpoint = f"http://127.0.0.1:{port}"
    env = {"AWS_ACCESS_KEY_ID": "testing", "AWS_SECRET_ACCESS_KEY": "testing", "AWS_DEFAULT_REGION": "us-east-1"}
    try:
        boto3.client(
            "s3",
            endpoint_url=endpoint,
            **{
                "aws_access_key_id": "testing",
                "aws_secret_access_key": "testing",
                "region_name": "us-east-1",
            },
        ).create_bucket(Bucket="xmodal-test")
        commands = [
            ["remote", "add", "-d", "store", "s3://xmodal-test/dvcstore"],
            ["remote", "modify", "store", "endpointurl", endpoint],
        ]
        yield commands, env
    finally:
        server.stop()


@pytest.mark.parametrize("remote", ["local_remote", "s3_remote"])
def test_dataset_round_trip_through_a_remote(remote, request, tiny_raw, tmp_path):
    commands, env = request.getfixturevalue(remote)
    repo = init_repo(tmp_path / "lab")
    shutil.copytree(tiny_raw, repo / "data/raw/tiny")
    before = tree_digest(repo / "data/raw/tiny")
    run([*DVC, "add", "data/raw/tiny"], repo)
    for command in commands:
        run([*DVC, *command], repo)
    run([*DVC, "push"], repo, env)
    shutil.rmtree(repo / ".dvc/cache")
    shutil.rmtree(repo / "data/raw/tiny")
    run([*DVC, "pull"], repo, env)
    assert tree_digest(repo / "data/raw/tiny") == before
    assert "in sync" in run([*DVC, "status", "--cloud"], repo, env)


def planned(workdir: Path, *targets: str, overrides: tuple[Path, ...] = ()) -> dict[str, int]:
    result = snakemake(workdir, "-n", *targets, "--configfile", "config/quick.yaml", *map(str, overrides))
    assert result.returncode == 0, result.stderr[-3000:]
    return planned_jobs(result.stdout + result.stderr)


@pytest.fixture(scope="module")
def published(quick_run, tmp_path_factory):
    """The quick run, published: a git repository whose data and models were pushed to a local remote."""
    assert quick_run[1].returncode == 0, quick_run[1].stderr[-3000:]
    base = tmp_path_factory.mktemp("share")
    origin = base / "origin"
    shutil.copytree(quick_run[0], origin, symlinks=True)  # copy2 keeps the timestamps
    for name in (".gitignore", ".dvcignore"):
        shutil.copy2(REPO / name, origin / name)
    init_repo(origin)
    result = snakemake(origin, "--cores", "1", "publish", "--configfile", "config/quick.yaml")
    assert result.returncode == 0, result.stderr[-3000:]
    run([*DVC, "remote", "add", "-d", "store", str(base / "remote")], origin)
    run([*DVC, "push"], origin)
    run([*GIT, "add", "-A"], origin)
    run([*GIT, "commit", "-qm", "quick run, published"], origin)
    return base, origin


@pytest.mark.slow
def test_clone_pull_reuses_data_and_models(published):
    base, origin = published
    pointers = run([*GIT, "ls-files", "*.dvc"], origin).split()
    assert "data/raw/twin-quick.dvc" in pointers and "results/twin-quick/reproduction/phase2.dvc" in pointers
    assert "results/twin-quick/reproduction/phase2/head/seed0/model.pt" not in run([*GIT, "ls-files"], origin)
    clone = base / "clone"
    run([*GIT, "clone", "-q", str(origin), str(clone)], base)
    run([*DVC, "pull"], clone)
    for folder in ("data/raw/twin-quick", "data/processed/twin-quick", "results/twin-quick/phase1"):
        assert tree_digest(clone / folder) == tree_digest(origin / folder), folder
    # pulled files carry new timestamps in no particular order: mark them up to date once
    result = snakemake(clone, "--touch", "--cores", "1", "published", "--configfile", "config/quick.yaml")
    assert result.returncode == 0, result.stderr[-3000:]
    after_pull = planned(clone, "all", "ablations")
    assert not RECOMPUTE & set(after_pull), after_pull
    assert after_pull["evaluate_experiment"] >= 1  # evaluation is not shared: it reruns, from the pulled models
    # provenance was recorded by the touch: a phase-2 change adds phase-2 training and nothing else
    override = base / "lr.yaml"
    override.write_text(yaml.safe_dump({"learning": {"phase2": {"lr": 0.001}}}))
    jobs = planned(clone, "all", "ablations", overrides=(override,))
    assert set(jobs) - set(after_pull) == {"train_haptic"}, jobs


@pytest.mark.slow
def test_dvc_source_pulls_the_named_dataset(published):
    base, origin = published
    clone = base / "clone-dvc-source"
    run([*GIT, "clone", "-q", str(origin), str(clone)], base)
    source = clone / "dvc-source.yaml"
    source.write_text(yaml.safe_dump({"data": {"source": "dvc"}}))
    jobs = planned(clone, "all", overrides=(source,))
    assert jobs["pull_dataset"] == 1 and not {"simulate_sequences", "describe_dataset"} & set(jobs), jobs
    result = snakemake(clone, "--cores", "1", "pull_dataset", "--configfile", "config/quick.yaml", str(source))
    assert result.returncode == 0, result.stderr[-3000:]
    assert tree_digest(clone / "data/raw/twin-quick") == tree_digest(origin / "data/raw/twin-quick")
