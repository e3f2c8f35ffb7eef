"""The SLURM profile (profiles/slurm): a dry run of the default DAG, and the quick configuration run
through a real single-node SLURM cluster on this machine, compared with a local run."""

from __future__ import annotations

import csv
import hashlib
import io
import os
import re
import shutil
import time
from pathlib import Path

import pytest
import yaml

from helpers.slurm_cluster import CannotStart, LocalSlurm
from helpers.workflow import REPO, SNAKEMAKE, copy_workflow, snakemake

PROFILE = REPO / "profiles" / "slurm" / "config.yaml"
TRAINING = ("train_vision", "train_haptic")
# Client commands hidden from the dry run, to show it needs no SLURM installation.
SLURM_CLIENTS = {"sbatch", "squeue", "sacct", "sinfo", "scontrol", "srun", "scancel", "sacctmgr", "sshare", "salloc"}


def profile() -> dict:
    return yaml.safe_load(PROFILE.read_text())


def evaluated(value, attempt: int = 1):
    """A profile resource as Snakemake evaluates it on the first attempt ("4000 * attempt" -> 4000)."""
    return eval(value, {"attempt": attempt}) if isinstance(value, str) else value


def planned_resources(output: str) -> list[tuple[str, dict[str, str]]]:
    """(rule, resources) of every job in a dry run's listing."""
    jobs = []
    for block in re.split(r"\n(?=(?:local)?(?:rule|checkpoint) \w+:\n)", output):
        head = re.match(r"(?:local)?(?:rule|checkpoint) (\w+):\n", block)
        if not head:
            continue
        line = re.search(r"^\s+resources: (.*)$", block, re.M)
        resources = dict(item.split("=", 1) for item in line.group(1).split(", ")) if line else {}
        jobs.append((head.group(1), resources))
    return jobs


def without_slurm_clients(tmp_path: Path) -> str:
    """A PATH with everything on the current PATH except the SLURM client commands."""
    farm = tmp_path / "bin"
    farm.mkdir()
    for folder in os.environ.get("PATH", "").split(os.pathsep):
        if not folder or not Path(folder).is_dir():
            continue
        for entry in Path(folder).iterdir():
            if entry.name in SLURM_CLIENTS or (farm / entry.name).exists():
                continue
            if entry.is_file() and os.access(entry, os.X_OK):
                (farm / entry.name).symlink_to(entry)
    return os.pathsep.join([str(Path(SNAKEMAKE).parent), str(farm)])


def test_profile_resources_are_complete():
    """Every heavy rule has memory and wall time; only the two training rules ask for a GPU."""
    prof = profile()
    assert prof["executor"] == "slurm"
    assert isinstance(prof["jobs"], int) and prof["jobs"] >= 44  # the 44 simulation shards at once
    assert {"mem_mb", "runtime"} <= set(prof["default-resources"])
    heavy = {
        "simulate_sequences",
        "simulate_snapshots",
        "ingest_sequences",
        "label_frames",
        "make_windows",
        "train_vision",
        "transfer_latent",
        "train_haptic",
        "evaluate_experiment",
        "evaluate_online",
    }
    assert heavy <= set(prof["set-resources"])
    for rule, res in prof["set-resources"].items():
        assert {"mem_mb", "runtime"} <= set(res), rule
        assert ("gpu" in res) == (rule in TRAINING), rule


def test_dry_run_plans_default_dag_with_profile_resources(tmp_path, monkeypatch):
    """`snakemake -n --profile profiles/slurm` needs no SLURM commands (sbatch, sinfo, ... hidden from
    PATH here): a dry run never builds an sbatch call. It plans the training jobs with the profile's
    GPU, memory and wall time, and the partition from XMODAL_SLURM_PARTITION."""
    workdir = copy_workflow(tmp_path / "wf")
    monkeypatch.setenv("PATH", without_slurm_clients(tmp_path))
    monkeypatch.setenv("XMODAL_SLURM_PARTITION", "gpu-test")
    monkeypatch.delenv("XMODAL_SLURM_ACCOUNT", raising=False)
    assert shutil.which("sbatch") is None

    result = snakemake(workdir, "-n", "--profile", "profiles/slurm", timeout=300)
    log = result.stdout + result.stderr
    assert result.returncode == 0, log[-4000:]
    assert "Using profiles profiles/slurm" in log

    prof = profile()
    jobs = planned_resources(result.stdout)
    rules = [rule for rule, _ in jobs]
    for rule in (*TRAINING, "transfer_latent", "simulate_sequences", "evaluate_online"):
        assert rule in rules, f"{rule} not planned"
    stats = dict(re.findall(r"^(\w+)\s+(\d+)$", result.stdout.split("Job stats:")[1], re.M))
    for rule in TRAINING:
        assert int(stats[rule]) == rules.count(rule) >= 1

    for rule, res in jobs:
        if rule == "all":
            continue
        assert res.get("slurm_partition") == "gpu-test", (rule, res)
        assert "slurm_account" not in res, (rule, res)
        wanted = {**prof["default-resources"], **prof["set-resources"].get(rule, {})}
        assert int(res["runtime"]) == evaluated(wanted["runtime"]), (rule, res)
        if rule in prof["set-resources"]:
            assert int(res["mem_mb"]) == evaluated(wanted["mem_mb"]), (rule, res)
        assert ("gpu" in res) == (rule in TRAINING), (rule, res)
        if rule in TRAINING:
            assert int(res["gpu"]) == prof["set-resources"][rule]["gpu"] == 1
            assert int(res["mem_mb"]) >= 4000

    # Without the variable the profile names no partition; the plugin then takes SLURM's default one.
    monkeypatch.delenv("XMODAL_SLURM_PARTITION")
    again = snakemake(workdir, "-n", "--profile", "profiles/slurm", timeout=300)
    assert again.returncode == 0, (again.stdout + again.stderr)[-4000:]
    assert not any("slurm_partition" in res for _, res in planned_resources(again.stdout))


# ---------------------------------------------------------------------------------------------------
# The quick configuration through a real single-node cluster.


def comparable(root: Path) -> dict[str, str]:
    """sha256 of every file under data/ and results/twin-quick/, except what records wall time: the
    benchmark TSVs, the `seconds` column of training histories, and SVG figures (matplotlib writes the
    date and random clip-path ids into them; the PNGs of the same figures are compared)."""
    out = {}
    for top in ("data", "results/twin-quick"):
        for path in sorted((root / top).rglob("*")):
            rel = path.relative_to(root).as_posix()
            if not path.is_file() or "/benchmarks/" in rel or path.suffix == ".svg":
                continue
            data = path.read_bytes()
            if path.name == "history.csv":
                rows = list(csv.reader(io.StringIO(data.decode())))
                drop = rows[0].index("seconds")
                data = "\n".join(",".join(r[:drop] + r[drop + 1 :]) for r in rows).encode()
            out[rel] = hashlib.sha256(data).hexdigest()
    return out


def write_test_profile(workdir: Path, logdir: Path) -> Path:
    """profiles/slurm with what a CPU-only test cluster needs: no GPU request, squeue for job status
    (no slurmdbd, so no sacct), quick status polls, no retries (a failure must show), kept job logs."""
    prof = profile()
    for res in prof["set-resources"].values():
        res.pop("gpu", None)
    prof.update(
        {
            "retries": 0,
            "latency-wait": 10,
            "slurm-status-command": "squeue",
            "slurm-init-seconds-before-status-checks": 2,
            "slurm-keep-successful-logs": True,
            "slurm-logdir": str(logdir),
        }
    )
    folder = workdir / "profiles" / "slurm-test"
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text(yaml.safe_dump(prof, sort_keys=False))
    return folder


# about 15 minutes on 2 cores (85 jobs, two Snakemake start-ups each): too long for CI, so opt-in
# with `make test-cluster` (pytest -m cluster)
@pytest.mark.slow
@pytest.mark.cluster
def test_quick_config_through_slurm_matches_local(quick_run, tmp_path, monkeypatch):
    """The quick configuration (targets all, ablations) submitted job by job to a real single-node
    SLURM cluster started here gives the same files as the local `--cores 2` run of the conftest
    fixture `quick_run`. Skips only when the cluster itself cannot start."""
    local_dir, local = quick_run
    assert local.returncode == 0, local.stderr[-4000:]
    cluster = LocalSlurm(tmp_path / "cluster")
    try:
        try:
            cluster.start()
            cluster.smoke()
        except CannotStart as why:
            pytest.skip(f"a single-node SLURM cluster cannot start on this machine: {why}")

        for name, value in {**cluster.env(), "XMODAL_SLURM_PARTITION": cluster.partition}.items():
            monkeypatch.setenv(name, value)
        monkeypatch.delenv("XMODAL_SLURM_ACCOUNT", raising=False)
        slurm_dir = copy_workflow(tmp_path / "slurm")
        write_test_profile(slurm_dir, tmp_path / "slurm-logs")
        start = time.monotonic()
        run = snakemake(
            slurm_dir,
            "--profile",
            "profiles/slurm-test",
            "all",
            "ablations",
            "--configfile",
            "config/quick.yaml",
            timeout=3600,
        )
        seconds = time.monotonic() - start
        log = run.stdout + run.stderr
        assert run.returncode == 0, log[-6000:]
    finally:
        cluster.stop()

    # Every job but the input-only targets went through sbatch, and the jobs' SLURM logs name them.
    submitted = re.findall(r"Job \d+ has been submitted with SLURM jobid (\d+)", log)
    planned = {rule: int(n) for rule, n in re.findall(r"^(\w+)\s+(\d+)$", log.split("Job stats:")[1], re.M)}
    expected_jobs = planned["total"] - planned.get("all", 0) - planned.get("ablations", 0)
    assert len(set(submitted)) == len(submitted) == expected_jobs, (len(submitted), planned)
    job_logs = {p.parts[len((tmp_path / "slurm-logs").parts)] for p in (tmp_path / "slurm-logs").rglob("*.log")}
    assert {"rule_train_vision", "rule_train_haptic", "rule_simulate_sequences"} <= job_logs

    expected, got = comparable(local_dir), comparable(slurm_dir)
    assert len(expected) > 500 and any(k.endswith("model.pt") for k in expected)
    assert sorted(got) == sorted(expected)
    differ = sorted(k for k in expected if expected[k] != got[k])
    assert not differ, (
        f"{len(differ)} of {len(expected)} files differ between the SLURM and the local run: {differ[:20]}"
    )
    print(
        f"quick configuration through SLURM: {seconds:.0f} s, {len(submitted)} sbatch jobs, "
        f"{len(expected)} files identical to the local run"
    )
