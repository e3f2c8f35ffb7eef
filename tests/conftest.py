import copy
import json
import logging
import os
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml
from filelock import FileLock

os.environ.setdefault("MUJOCO_GL", "egl")

from helpers.workflow import REPO, copy_workflow, snakemake  # noqa: E402
from xmodal.raw.format import sequence_shard, snapshot_shard, write_metadata  # noqa: E402
from xmodal.raw.objects import load_objects  # noqa: E402
from xmodal.sim.metadata import twin_metadata  # noqa: E402
from xmodal.sim.record import simulate_sequences, simulate_snapshots  # noqa: E402

TINY_OBJECTS = ["prism_wood", "sphere_small"]


@pytest.fixture(autouse=True)
def torch_global_settings():
    """Each test starts from torch's process-wide settings as they were: a training call or a
    benchmark sets deterministic mode, its NaN fill and the thread count for the whole process."""
    import torch

    before = (
        torch.are_deterministic_algorithms_enabled(),
        torch.utils.deterministic.fill_uninitialized_memory,
        torch.get_num_threads(),
    )
    yield
    torch.use_deterministic_algorithms(before[0])
    torch.utils.deterministic.fill_uninitialized_memory = before[1]
    torch.set_num_threads(before[2])


@pytest.fixture(autouse=True)
def root_log_handlers():
    """A workflow step run in a test (core.logs.run_step) points the root logger at the job's log file:
    give the next test the handlers back."""
    handlers = logging.getLogger().handlers[:]
    yield
    for handler in logging.getLogger().handlers:
        handler.close()
    logging.getLogger().handlers[:] = handlers


def merged(base: dict, override: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in override.items():
        out[key] = merged(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


@pytest.fixture(scope="session")
def config() -> dict:
    return yaml.safe_load((REPO / "config/config.yaml").read_text())


@pytest.fixture(scope="session")
def quick_config(config) -> dict:
    return merged(config, yaml.safe_load((REPO / "config/quick.yaml").read_text()))


@pytest.fixture(scope="session")
def objects():
    return load_objects(REPO / "config/objects.yaml")


@pytest.fixture(scope="session")
def tiny_raw(tmp_path_factory, quick_config, objects) -> Path:
    """A small raw dataset from the twin: two objects, one 300-step sequence and two snapshots each."""
    root = tmp_path_factory.mktemp("raw") / "tiny"
    sim = quick_config["simulation"]
    records = [r for r in objects.to_records() if r["id"] in TINY_OBJECTS]
    write_metadata(root / "dataset.yaml", twin_metadata("tiny", sim, records, objects.shape_classes))
    for oid in TINY_OBJECTS:
        simulate_sequences(sequence_shard(root, "train", oid), objects.get(oid), sim, "train", 1)
        simulate_snapshots(snapshot_shard(root, "train", oid), objects.get(oid), sim, "train", 2)
    return root


@pytest.fixture
def raw_copy(tiny_raw, tmp_path) -> Path:
    """A writable copy of the tiny dataset, to corrupt."""
    dest = tmp_path / "tiny"
    shutil.copytree(tiny_raw, dest)
    return dest


QUICK_RUN = ("--cores", "2", "all", "ablations", "--configfile", "config/quick.yaml")


def build_quick_run(workdir: Path) -> subprocess.CompletedProcess:
    copy_workflow(workdir)
    return snakemake(workdir, *QUICK_RUN)


@pytest.fixture(scope="session")
def quick_run(tmp_path_factory):
    """A private copy of the workflow after the quick configuration ran through every rule.

    Under pytest-xdist the run is built once for the whole test run, by the first worker that asks
    (the others wait on a lock), and each worker gets its own copy of it (mtimes kept, so Snakemake
    finds it up to date): tests that edit or corrupt their workdir never meet another worker's."""
    if os.environ.get("PYTEST_XDIST_WORKER") is None:
        workdir = tmp_path_factory.mktemp("quick")
        return workdir, build_quick_run(workdir)
    shared = tmp_path_factory.getbasetemp().parent  # one folder for all workers of this run
    built, record = shared / "quick_run", shared / "quick_run.json"
    with FileLock(shared / "quick_run.lock"):
        if not record.exists():
            result = build_quick_run(built)
            record.write_text(
                json.dumps({"returncode": result.returncode, "stdout": result.stdout, "stderr": result.stderr})
            )
    done = json.loads(record.read_text())
    workdir = tmp_path_factory.mktemp("quick")
    shutil.copytree(built, workdir, symlinks=True, dirs_exist_ok=True)
    return workdir, subprocess.CompletedProcess(QUICK_RUN, done["returncode"], done["stdout"], done["stderr"])
