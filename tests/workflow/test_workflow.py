"""The DAG as a user meets it: lint, dry-run, config validation, and the quick run end to end."""

import json
import os
import re
import shlex
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from helpers.workflow import REPO, SNAKEMAKE, copy_workflow, planned_jobs, snakemake, tree_digest
from xmodal.core.sources import package_sources

DATA_RULES = [
    "describe_dataset",
    "simulate_sequences",
    "simulate_snapshots",
    "ingest_sequences",
    "fit_scalers",
    "label_frames",
    "label_snapshots",
    "audit_labels",
    "make_windows",
    "build_snapshot_set",
    "check_informativeness",
    "check_twin_physics",
    "digest_twin",
    "train_vision",
    "transfer_latent",
    "train_haptic",
    "summarise_experiment",
]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return copy_workflow(tmp_path_factory.mktemp("wf"))


def test_lint_is_clean(workdir):
    result = snakemake(workdir, "--lint")
    assert result.returncode == 0, result.stdout + result.stderr


def test_dry_run_lists_the_whole_data_dag(workdir):
    result = snakemake(workdir, "-n")
    assert result.returncode == 0, result.stderr
    jobs = planned_jobs(result.stdout + result.stderr)
    assert set(DATA_RULES) <= set(jobs)
    # paper scale: 9 train + 9 test + 8 untrained sequence shards, 9 + 9 snapshot shards
    assert jobs["simulate_sequences"] == 26
    assert jobs["simulate_snapshots"] == 18
    assert jobs["make_windows"] == 3
    # 10 seeds; head, none and the references gru_none, gru_head, trees, each run's seeds batched
    assert jobs["train_vision"] == 10 and jobs["train_haptic"] == 5


def test_the_longest_chain_goes_first(workdir):
    """Shard readers, then the snapshot sets, phase 1 and the transfer, before phase 2 waits beside them
    (Snakemake passes no priority on to a job's inputs, so each job of the chain carries its own)."""
    result = snakemake(workdir, "-n")
    assert result.returncode == 0, result.stderr
    priorities, rule = {}, None
    for line in result.stdout.splitlines():
        if match := re.match(r"(?:localrule|rule|checkpoint) (\w+):", line):
            rule = match.group(1)
            priorities.setdefault(rule, 0)
        elif match := re.match(r"\s+priority: (\d+)", line):
            priorities[rule] = int(match.group(1))
    assert {r: priorities[r] for r in ("ingest_sequences", "label_frames", "label_snapshots")} == dict.fromkeys(
        ("ingest_sequences", "label_frames", "label_snapshots"), 2
    )
    assert priorities["build_snapshot_set"] == priorities["train_vision"] == priorities["transfer_latent"] == 1
    assert priorities["train_haptic"] == 0 and priorities["simulate_sequences"] == 0


def test_the_data_efficiency_target_simulates_the_pool_only_when_asked(workdir):
    """Beyond the train split's sequences the twin records a pool, for the sizes that need it only."""
    result = snakemake(workdir, "-n", "data_efficiency", "--configfile", "config/quick.yaml")
    assert result.returncode == 0, result.stderr
    jobs = planned_jobs(result.stdout + result.stderr)
    # quick: 2 sizes x 3 runs; 4 train + 4 test + 1 untrained shards and a pool shard per training object
    assert jobs["train_haptic"] == 6 and jobs["collect_data_efficiency"] == 1 and jobs["simulate_sequences"] == 13
    assert "split=pool" in result.stdout + result.stderr
    default = snakemake(workdir, "-n", "--configfile", "config/quick.yaml")
    assert default.returncode == 0 and "split=pool" not in default.stdout + default.stderr


def test_the_robustness_target_adds_independent_twins_as_modules(workdir):
    """Each further twin is the workflow again under its own simulation seed, with its own jobs."""
    result = snakemake(workdir, "-n", "robustness")
    assert result.returncode == 0, result.stderr
    jobs = planned_jobs(result.stdout + result.stderr)
    for twin in ("twin_sim1", "twin_sim2"):
        # 5 seeds of head, none, the GRU pair and trees on each further twin
        assert jobs[f"{twin}_train_vision"] == 5 and jobs[f"{twin}_train_haptic"] == 5
        assert jobs[f"{twin}_simulate_sequences"] == jobs["simulate_sequences"]
    assert jobs["decide_robustness"] == 1 and jobs["train_vision"] == 10
    assert "results/twin_sim1/reproduction/evaluation/per_seed.csv" in result.stdout + result.stderr
    default = snakemake(workdir, "-n")
    assert not any(name.startswith("twin_sim") for name in planned_jobs(default.stdout + default.stderr))


@pytest.mark.parametrize(
    "override, key",
    [
        ({"windows": {"length": 250, "stride": 0}}, "stride"),
        ({"windows": {"length": 5000, "stride": 50}}, "windows.length"),
        ({"windwos": {"length": 250}}, "windwos"),
        ({"simulation": {"motion": {"tilt_degs": 30}}}, "tilt_degs"),
        ({"labelling": {"min_area_px": -3}}, "min_area_px"),
        ({"data": {"source": "path"}}, "data.path"),
        ({"data": {"source": "path", "path": "no/such/folder"}}, "no/such/folder"),
        ({"data": {"source": "ftp"}}, "ftp"),
        ({"learning": {"references": {"gru": {"patch_steps": 300}}}}, "patches of 300 steps do not fit"),
        ({"data": {"source": "dvc"}}, "data/raw/twin.dvc is missing"),
    ],
)
def test_invalid_config_fails_before_any_job(workdir, tmp_path, override, key):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(override))
    result = snakemake(workdir, "-n", "--configfile", str(bad))
    assert result.returncode != 0
    assert key in result.stdout + result.stderr
    assert not (workdir / "data").exists()


@pytest.mark.slow
def test_quick_configuration_end_to_end(quick_run):
    workdir, result = quick_run
    assert result.returncode == 0, result.stderr[-4000:]
    results = workdir / "results/twin-quick"
    audit = json.loads((results / "label_audit/summary.json").read_text())
    for kind in ("snapshot", "sequence frame"):
        assert audit[kind]["position_error_mm_mean"] <= 2.0
        assert audit[kind]["orientation_error_deg_mean"] <= 3.0
        assert audit[kind]["unlabelled"] == 0  # every twin frame passes the plausibility checks
    check = json.loads((results / "data_checks/informativeness.json").read_text())
    assert 0.0 <= check["shape_accuracy"] <= 1.0 and check["position_error_mm"] > 0
    assert (results / "label_audit/label_audit.png").stat().st_size > 10_000
    windows = np.load(workdir / "data/processed/twin-quick/windows/L100_S50/train.npz")
    # quick: 4 train objects x 2 sequences x ((300 - 100) / 50 + 1) windows
    assert windows["X"].shape == (4 * 2 * 5, 100, 30)
    assert windows["y"].shape == (40, 5)
    x = windows["X"]
    assert np.isfinite(x).all() and x.min() >= 0.2 - 1e-6 and x.max() <= 0.8 + 1e-6  # train split fits the scalers
    snaps = np.load(workdir / "data/processed/twin-quick/snapshots/test.npz")
    assert snaps["images"].shape == (4 * 2, 96, 96, 3) and snaps["images"].dtype == np.uint8
    summary = (results / "reproduction/summary.csv").read_text()
    for model in ("vision (phase 1)", "phase 2: head", "phase 2: none", "phase 2: distill", "phase 2: init_state"):
        assert model in summary
    # nothing left to do: the DAG is complete and up to date
    evaluation = json.loads((results / "reproduction/evaluation/summary.json").read_text())
    assert {r["model"] for r in evaluation["reproduction"]} == {
        "vision (phase 1)",
        "proposed (head)",
        "baseline (none)",
    }
    for name in ("latent_pca", "training_curves", "error_boxplots", "shape_confusion", "untrained"):
        assert (results / f"reproduction/figures/{name}.png").stat().st_size > 10_000
        assert (results / f"reproduction/figures/{name}.svg").exists()
    for axis in ("alpha", "window", "modality"):
        assert axis in (results / f"ablations/{axis}.csv").read_text()
        assert (results / f"paper/figures/ablation_{axis}.png").stat().st_size > 10_000
    paper = (results / "paper/reproduction.md").read_text()
    assert "23.80" in paper and "Ablation" in paper and "figures/latent_pca.png" in paper
    import pandas as pd

    repro = pd.read_csv(results / "reproduction/evaluation/reproduction.csv")
    ours = repro[(repro["model"] == "proposed (head)") & (repro["metric"] == "position_error_mm")]["value"].iloc[0]
    assert f"{ours:.2f}" in paper  # the document carries the pipeline's own numbers
    online = pd.read_csv(results / "reproduction/online/errors.csv")
    assert set(online["output"]) == {"raw", "lowpass", "tracked"}
    again = snakemake(workdir, "all", "ablations", "-n", "--configfile", "config/quick.yaml")
    assert "Nothing to be done" in again.stdout + again.stderr


DATA_JOBS = {
    "simulate_sequences",
    "simulate_snapshots",
    "describe_dataset",
    "ingest_sequences",
    "label_frames",
    "label_snapshots",
    "fit_scalers",
    "build_snapshot_set",
}


def planned_after(workdir, tmp_path, override: dict) -> dict[str, int]:
    extra = tmp_path / "override.yaml"
    extra.write_text(yaml.safe_dump(override))
    result = snakemake(workdir, "-n", "--configfile", "config/quick.yaml", str(extra))
    assert result.returncode == 0, result.stderr
    return planned_jobs(result.stdout + result.stderr)


@pytest.mark.slow
def test_changing_alpha_reruns_phase1_and_what_follows_only(quick_run, tmp_path):
    workdir = quick_run[0]
    jobs = planned_after(workdir, tmp_path, {"learning": {"phase1": {"alpha": 0.5}}})
    # quick ablations: alpha [alpha_0, reproduction], window [window_short, reproduction], shape_loss
    # [reproduction, class_loss] (no beta axis). New phase-1 model: reproduction's, shared with
    # window_short and class_loss; alpha_0 sets its own alpha. Transfers: two windows (class_loss shares
    # reproduction's). Phase 2: the transfer runs (head, distill, init_state, gru_head, gru_distill) of
    # reproduction and window_short, and class_loss's head; runs from scratch do not depend on phase 1.
    assert jobs["train_vision"] == 1 and jobs["transfer_latent"] == 2
    assert jobs["train_haptic"] == 11
    assert not DATA_JOBS & set(jobs) and "make_windows" not in jobs


@pytest.mark.slow
def test_changing_the_window_reruns_windows_and_phase2_only(quick_run, tmp_path):
    workdir = quick_run[0]
    jobs = planned_after(workdir, tmp_path, {"windows": {"length": 150, "stride": 50}})
    # reproduction (8 runs), alpha_0 (head), class_loss (head, none) and the 4 modality experiments
    # (none, trees) use the default window; window_short keeps its own
    assert jobs["make_windows"] == 3 and jobs["train_haptic"] == 19 and jobs["transfer_latent"] == 2
    assert "train_vision" not in jobs and not DATA_JOBS & set(jobs)


def test_the_twin_never_writes_into_recorded_data(tmp_path):
    workdir = copy_workflow(tmp_path / "wf")
    lab = workdir / "data/raw/lab"
    lab.mkdir(parents=True)
    (lab / "dataset.yaml").write_text(yaml.safe_dump({"format_version": 1, "name": "lab", "source": "rosbag"}))
    result = snakemake(workdir, "-n", "--config", "dataset=lab")
    assert result.returncode != 0 and "holds recorded data" in result.stdout + result.stderr
    assert sorted(p.name for p in lab.iterdir()) == ["dataset.yaml"]


@pytest.mark.slow
def test_path_source_reads_an_existing_folder_without_the_twin(quick_run, tmp_path):
    """data.source path: a lab's raw folder goes through the same DAG; nothing simulated, no truth checks."""
    workdir = quick_run[0]
    lab = {"dataset": "lab", "data": {"source": "path", "path": str(workdir / "data/raw/twin-quick")}}
    jobs = planned_after(workdir, tmp_path, lab)
    assert (
        jobs["ingest_sequences"] == 9 and jobs["train_haptic"] == 8
    )  # quick: 4 train + 4 test + 1 untrained; 4 strategies and 4 reference runs
    assert not {"simulate_sequences", "describe_dataset", "audit_labels", "check_twin_physics", "write_paper"} & set(
        jobs
    )


def test_a_config_alias_bomb_fails_fast(workdir, tmp_path):
    from core.test_yamlfile import alias_bomb

    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(alias_bomb())
    result = snakemake(workdir, "-n", "--configfile", str(bomb), timeout=120)
    assert result.returncode != 0 and "expands to more than" in result.stdout + result.stderr


@pytest.mark.slow
@pytest.mark.parametrize("module", ["evaluate/summary.py", "learn/models/haptic.py", "ingest/scaling.py"])
def test_editing_a_module_reruns_exactly_its_consumers(quick_run, module):
    """A touched module makes stale exactly the jobs whose script imports it (directly or not)."""
    workdir = quick_run[0]
    path = workdir / "src/xmodal" / module
    consumers = {
        s.stem
        for s in (workdir / "workflow/scripts").glob("*.py")
        if str(Path("src/xmodal") / module) in package_sources(s, workdir / "src")
        or str(workdir / "src/xmodal" / module) in package_sources(s, workdir / "src")
    }
    assert consumers
    source, stat = path.read_bytes(), path.stat()
    try:  # Snakemake compares checksums, so the edit must change the content
        path.write_bytes(source + b"\n# an edit\n")
        result = snakemake(workdir, "all", "ablations", "-n", "--configfile", "config/quick.yaml")
    finally:
        path.write_bytes(source)
        os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert result.returncode == 0, result.stderr
    jobs = re.findall(
        r"^(?:local)?(?:rule|checkpoint) (\w+):\n(.*?)(?=^\S|\Z)", result.stdout + result.stderr, re.S | re.M
    )
    reasons = [(rule, block.split("reason:")[-1].split("\n")[0]) for rule, block in jobs]
    # every consumer reruns; a job that does not import the module reruns only because an upstream job does
    # (Snakemake then names that reason alone, so a consumer downstream of another one may too)
    assert consumers <= {rule for rule, _ in reasons}
    for rule, reason in reasons:
        if f"src/xmodal/{module}" in reason:
            assert rule in consumers, (rule, reason)
        else:
            assert "updated by another job" in reason, (rule, reason)


@pytest.mark.slow
def test_editing_a_recording_file_in_place_reruns_what_reads_it(quick_run):
    """A recording is a folder whose own time does not change: its files are inputs one by one."""
    import cv2

    workdir = quick_run[0]
    frame = workdir / "data/raw/twin-quick/sequences/train/prism_wood/train-prism_wood-000/frames/0003.png"
    source, stat = frame.read_bytes(), frame.stat()
    try:
        image = cv2.imread(str(frame))
        image[5, 5] = 255 - image[5, 5]  # one pixel: same labels, different file
        cv2.imwrite(str(frame), image)
        result = snakemake(workdir, "all", "ablations", "-n", "--configfile", "config/quick.yaml")
    finally:
        frame.write_bytes(source)
        os.utime(frame, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert result.returncode == 0, result.stderr
    output = result.stdout + result.stderr
    blocks = re.findall(r"^(?:local)?(?:rule|checkpoint) (\w+):\n(.*?)(?=^\S|\Z)", output, re.S | re.M)
    edited = [rule for rule, block in blocks if "0003.png" in block.split("reason:")[-1].split("\n")[0]]
    assert sorted(edited) == ["ingest_sequences", "label_frames"], edited
    jobs = planned_jobs(output)
    assert jobs["ingest_sequences"] == 1 and jobs["label_frames"] == 1
    assert not {"simulate_sequences", "simulate_snapshots", "label_snapshots", "train_vision"} & set(jobs)


@pytest.mark.slow
def test_corrupt_recording_fails_cleanly_through_the_dag(quick_run):
    """After the quick run: truncate one raw recording and force ingestion to run again (runs last)."""
    workdir = quick_run[0]
    raw = workdir / "data/raw/twin-quick"
    victim = raw / "sequences/train/prism_wood/train-prism_wood-000/signals.parquet"
    victim.write_bytes(victim.read_bytes()[:200])
    before = tree_digest(raw)
    result = snakemake(workdir, "--cores", "1", "--configfile", "config/quick.yaml", "-R", "ingest_sequences")
    assert result.returncode != 0
    log = (workdir / "logs/twin-quick/ingest_sequences/train/prism_wood.log").read_text()
    assert str(victim.relative_to(workdir)) in log and "Parquet" in log
    assert not (workdir / "data/interim/twin-quick/signals/train/prism_wood.parquet").exists()
    assert tree_digest(raw) == before


def documented_commands() -> list[str]:
    """Every snakemake command README.md and docs/ show (inline or in code blocks), and every --config example."""
    found = []
    for doc in [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]:
        text = doc.read_text()
        blocks = re.findall(r"```bash\n(.*?)```", text, re.S)
        lines = [line.split("  #")[0].strip() for block in blocks for line in block.replace("\\\n", " ").splitlines()]
        inline = re.findall(r"`((?:snakemake |--config )[^`]+)`", text)
        for command in lines + inline:
            if command.startswith("--config"):
                command = f"snakemake {command}"
            if command.startswith("snakemake "):
                found.append(command)
    return sorted(set(found))


# commands that need what a dry run on a fresh copy cannot have: a user's own folder or a converted
# public dataset, a SLURM cluster, Kubernetes or conda (documented, not installed here), the pointers
# of a publish, or the shell variable of the sharing flow (tests/workflow/test_dvc.py)
NEEDS_MORE = (
    "data/raw/lab",
    "benchmarks/icub_grasp/config.yaml",
    "--profile profiles/slurm",
    "--executor kubernetes",
    "--sdm conda",
    "$CONFIG",
    "source: dvc",
    "--touch",
    "--report",
)


@pytest.mark.parametrize("command", documented_commands())
def test_documented_commands_plan_without_error(workdir, command):
    if any(part in command for part in NEEDS_MORE):
        pytest.skip("covered elsewhere: needs a user's data, a cluster or a publish")
    result = subprocess.run(
        [*shlex.split(command.replace("snakemake", SNAKEMAKE, 1)), "-n"], cwd=workdir, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
