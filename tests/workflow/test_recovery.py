"""After a killed run or a failed job the workflow says how to go on (issue 'Real logs, third pass', item 10):
`make recover` unlocks and continues with --rerun-incomplete, the default profile reruns incomplete jobs
by itself, and a failed job's run ends with the recovery line (the Snakefile's onerror)."""

import subprocess

import yaml

from helpers.workflow import REPO, copy_workflow, snakemake
from xmodal.core.logs import resume_hint


def test_make_recover_unlocks_then_reruns_what_was_left_incomplete():
    plan = subprocess.run(
        ["make", "-n", "recover", "CONFIG=config/quick.yaml", "TARGETS=ablations"],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.splitlines()
    commands = [line for line in plan if "snakemake" in line]
    assert len(commands) == 2, plan
    assert commands[0].endswith("snakemake --unlock --configfile config/quick.yaml")
    assert commands[1].endswith("snakemake --cores 2 --rerun-incomplete --configfile config/quick.yaml ablations")


def test_the_default_profile_reruns_incomplete_jobs():
    profile = yaml.safe_load((REPO / "profiles/default/config.yaml").read_text())
    assert profile["rerun-incomplete"] is True


def test_the_hint_names_the_config_file_the_run_used(monkeypatch):
    monkeypatch.chdir(REPO)  # Snakemake hands the handler absolute paths: shown relative to the workflow
    hint = resume_hint("logs/twin-quick", [REPO / "config/quick.yaml"])
    assert "make recover CONFIG=config/quick.yaml" in hint
    assert "logs/twin-quick/" in hint and "docs/cluster.md" in hint
    assert "`make recover` removes" in resume_hint("logs/twin", [])  # the default config: no CONFIG=
    assert "If a run was killed" in (REPO / "docs/cluster.md").read_text()


def test_a_failed_job_ends_the_run_with_the_recovery_line(tmp_path):
    workdir = copy_workflow(tmp_path / "copy")
    (workdir / "workflow/scripts/describe_dataset.py").write_text('raise SystemExit("broken on purpose")\n')
    run = snakemake(workdir, "data/raw/twin-quick/dataset.yaml", "--cores", "1", "--configfile", "config/quick.yaml")
    assert run.returncode != 0
    assert "broken on purpose" in run.stderr
    assert "xmodal: a job failed; each job's log is under logs/twin-quick/" in run.stderr
    assert "`make recover CONFIG=config/quick.yaml`" in run.stderr
