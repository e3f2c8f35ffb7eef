"""Sharing data and models with DVC: remote round trips, and clone -> pull -> nothing recomputed."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

from helpers.workflow import REPO, copy_workflow, planned_jobs, snakemake, tree_digest
from xmodal.evaluate.models import CONSTANT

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


def doc_block(path: Path, marker: str) -> list[str]:
    """The command lines of the fenced bash block that follows `<!-- marker -->` in a document."""
    text = path.read_text()
    block = text.split(f"<!-- {marker} -->", 1)[1].split("```bash\n", 1)[1].split("```", 1)[0]
    return [line for line in block.splitlines() if line.strip() and not line.lstrip().startswith("#")]


def as_written(lines: list[str], **values: str) -> str:
    """A shell script of the documented lines, with the placeholders filled and the quick configuration."""
    script = "\n".join(["set -euo pipefail", *lines])
    for name, value in values.items():
        script = script.replace(f"<{name}>", value)
    return script.replace("CONFIG=config/config.yaml", "CONFIG=config/quick.yaml")


def shell(script: str, cwd: Path) -> subprocess.CompletedProcess:
    """Run documented commands as a user would, with this environment's snakemake, dvc and git on PATH."""
    names = {
        "GIT_AUTHOR_NAME": "xmodal-test",
        "GIT_COMMITTER_NAME": "xmodal-test",
        "GIT_AUTHOR_EMAIL": "test@xmodal.invalid",
        "GIT_COMMITTER_EMAIL": "test@xmodal.invalid",
    }
    env = {**os.environ, **names, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    return subprocess.run(["bash", "-c", script], cwd=cwd, capture_output=True, text=True, env=env)


SHARING = REPO / "docs/sharing.md"


@pytest.fixture(scope="module")
def published(quick_run, tmp_path_factory):
    """The quick run in a git repository, published and pushed by the owner's commands of docs/sharing.md."""
    assert quick_run[1].returncode == 0, quick_run[1].stderr[-3000:]
    base = tmp_path_factory.mktemp("share")
    origin = base / "origin"
    shutil.copytree(quick_run[0], origin, symlinks=True)  # copy2 keeps the timestamps
    for name in (".gitignore", ".dvcignore"):
        shutil.copy2(REPO / name, origin / name)
    init_repo(origin)
    run([*GIT, "add", "-A"], origin)  # the workflow itself; data and results are ignored
    run([*GIT, "commit", "-qm", "the workflow"], origin)
    result = shell(as_written(doc_block(SHARING, "owner"), **{"remote-url": str(base / "remote")}), origin)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return base, origin


@pytest.mark.slow
def test_a_colleague_follows_the_documented_commands(published):
    base, origin = published
    tracked = run([*GIT, "ls-files"], origin).split()
    assert {
        "data/raw/twin-quick.dvc",
        "results/twin-quick/reproduction/phase2.dvc",
        ".dvc/config",
        "results/twin-quick/published.json",
    } <= set(tracked)
    assert "results/twin-quick/reproduction/phase2/head/seed0/model.pt" not in tracked
    manifest = json.loads((origin / "results/twin-quick/published.json").read_text())
    # quick has no beta axis; its shape-loss axis adds class_loss, its modality axis one per sensor group
    modality = [f"modality_{g}" for g in ("force_torque", "mic", "pose", "tactile")]
    assert manifest["experiments"] == ["reproduction", "alpha_0", "class_loss", *modality, "window_short"]
    steps = doc_block(SHARING, "colleague")
    setup, last = steps[:-1], steps[-1]
    started = time.perf_counter()
    result = shell(as_written(setup, **{"repo-url": str(origin)}), base)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    clone = base / "xmodal"
    for folder in ("data/raw/twin-quick", "data/processed/twin-quick", "results/twin-quick/phase1"):
        assert tree_digest(clone / folder) == tree_digest(origin / folder), folder
    after_pull = planned(clone, "all", "ablations")
    assert not RECOMPUTE & set(after_pull), after_pull
    assert after_pull["evaluate_experiment"] >= 1  # evaluation is not shared: it reruns, from the pulled models
    # provenance was recorded by the touch: a phase-2 change adds phase-2 training and nothing else
    override = base / "lr.yaml"
    override.write_text(yaml.safe_dump({"learning": {"phase2": {"lr": 0.001}}}))
    jobs = planned(clone, "all", "ablations", overrides=(override,))
    assert set(jobs) - set(after_pull) == {"train_haptic"}, jobs
    result = shell(as_written(["CONFIG=config/config.yaml", last]), clone)
    assert result.returncode == 0, result.stderr[-3000:]
    print(
        f"colleague: pull, touch and the run after it took {time.perf_counter() - started:.0f} s; "
        f"planned after the pull: {after_pull}; after an lr change: {jobs}"
    )


@pytest.mark.slow
def test_the_touch_refuses_a_clone_that_differs_from_the_manifest(published):
    base, origin = published
    clone = base / "clone-differs"
    run([*GIT, "clone", "-q", str(origin), str(clone)], base)
    run([*DVC, "pull"], clone)
    override = base / "other-lr.yaml"
    override.write_text(yaml.safe_dump({"learning": {"phase2": {"lr": 0.001}}}))
    touch = ("--touch", "--cores", "1", "published", "--configfile", "config/quick.yaml")
    result = snakemake(clone, *touch, str(override))
    assert result.returncode != 0 and "the config differs in learning.phase2.lr" in result.stdout + result.stderr
    edited = clone / "src/xmodal/evaluate/summary.py"
    edited.write_text(edited.read_text() + "\n# a local edit\n")
    result = snakemake(clone, *touch)
    assert result.returncode != 0 and "src/xmodal/evaluate/summary.py" in result.stdout + result.stderr
    assert not (clone / ".snakemake/metadata").exists() or not any((clone / ".snakemake/metadata").iterdir())


def test_the_make_targets_of_the_readme_run_the_documented_commands():
    """README.md shows make targets; they must expand to the commands docs/sharing.md gives (and the test runs)."""
    readme = doc_block(REPO / "README.md", "sharing")
    documented = {
        line.split("#")[0].strip().replace("$CONFIG", "config/quick.yaml")
        for marker in ("owner", "colleague")
        for line in doc_block(SHARING, marker)
    }
    bin_dir = f"{Path(sys.executable).parent}/"
    targets = {
        target for line in readme for target in ("publish", "pull", "reproduce") if f"make {target} CONFIG=" in line
    }
    assert targets == {"publish", "pull", "reproduce"}
    for line in readme:
        for target in ("publish", "pull", "reproduce"):
            if f"make {target} CONFIG=" in line:
                out = subprocess.run(
                    [
                        "make",
                        "-n",
                        "-C",
                        str(REPO),
                        target,
                        "CONFIG=config/quick.yaml",
                        f"VENV={Path(sys.executable).parents[1]}",
                    ],
                    capture_output=True,
                    text=True,
                ).stdout
                commands = [c.replace(bin_dir, "").strip() for c in out.splitlines() if c.startswith(bin_dir)]
                commands = [c for c in commands if not c.startswith("pip ")]
                assert commands and set(commands) <= documented, (target, commands)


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
    shutil.rmtree(clone / "data/raw/twin-quick/snapshots/train/prism_wood")  # a damaged copy: named, not guessed at
    result = snakemake(clone, "-n", "all", "--configfile", "config/quick.yaml", str(source))
    output = result.stdout + result.stderr
    assert result.returncode != 0 and "lacks the snapshot shard(s)" in output, output[-2000:]
    assert "'data/raw/twin-quick/snapshots/train/prism_wood'" in output


@pytest.mark.slow
def test_a_camera_free_dataset_shared_through_dvc_runs_in_a_clone(local_remote, tmp_path):
    """A lab versions its camera-free dataset with `dvc add`; a colleague's clone reads it with
    data.source dvc. Before the pull the DAG cannot know that it lacks snapshots: the first run pulls
    and stops, naming the reason and keeping what it pulled; the second plans without phase 1 and runs."""
    from helpers.real_bag import SPLITS, write_inputs
    from xmodal.importers import import_rosbag

    lab = init_repo(copy_workflow(tmp_path / "lab"))
    for name in (".gitignore", ".dvcignore"):
        shutil.copy2(REPO / name, lab / name)
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    import_rosbag(*write_inputs(inputs)[:2], lab / "data/raw/kuka")
    run([*DVC, "add", "data/raw/kuka"], lab)
    for command in local_remote[0]:
        run([*DVC, *command], lab)
    run([*DVC, "push"], lab)
    run([*GIT, "add", "-A"], lab)
    run([*GIT, "commit", "-qm", "the lab's dataset"], lab)
    clone = tmp_path / "clone"
    run([*GIT, "clone", "-q", str(lab), str(clone)], tmp_path)
    source = clone / "kuka.yaml"
    data = {"source": "dvc", "objects": sorted({obj for _, obj in SPLITS})}
    source.write_text(yaml.safe_dump({"dataset": "kuka", "data": data}))
    args = ("--cores", "2", "all", "--configfile", "config/quick.yaml", str(source))
    first = snakemake(clone, *args)
    assert first.returncode != 0 and "data/raw/kuka, as pulled, has no snapshots" in first.stderr, first.stderr[-3000:]
    pulled = {p.relative_to(clone): p.read_bytes() for p in (clone / "data/raw/kuka").rglob("*") if p.is_file()}
    shared = {p.relative_to(lab): p.read_bytes() for p in (lab / "data/raw/kuka").rglob("*") if p.is_file()}
    assert {p: b for p, b in pulled.items() if p.name != ".snakemake_timestamp"} == shared  # pulled and kept
    assert not planned(clone, "all", overrides=(source,)).keys() & {"train_vision", "pull_dataset"}
    second = snakemake(clone, *args)
    assert second.returncode == 0, second.stderr[-3000:]
    assert "phase 1 and the runs" in second.stderr
    overall = pd.read_csv(clone / "results/kuka/reproduction/evaluation/overall.csv")
    assert set(overall["model"]) == {"baseline (none)", "GRU reference (none)", "ExtraTrees reference", CONSTANT}
