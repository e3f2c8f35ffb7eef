"""benchmarks/summarise_run.py: a timed run's record comes from its files, summed per rule."""

import json
from pathlib import Path

import pytest

from helpers.benchmarks import load_benchmark

summarise_run = load_benchmark("summarise_run")

TIME_OUTPUT = """\tCommand being timed: "snakemake --cores 2"
\tElapsed (wall clock) time (h:mm:ss or m:ss): 1:02:03.50
\tMaximum resident set size (kbytes): 1048576
"""
HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def bench(path: Path, seconds: float, load: float) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER + f"{seconds}\t0:00:00\t1\t1\t1\t1\t0\t0\t{load}\t1\n")


def test_a_run_is_summed_per_rule_and_strategy(tmp_path, capsys):
    work = tmp_path / "run"
    benchmarks = work / "results" / "twin" / "benchmarks"
    bench(benchmarks / "train_vision" / "vae" / "seed0.tsv", 100.4, 90.0)
    bench(benchmarks / "train_vision" / "vae" / "seed1.tsv", 50.2, 70.0)
    bench(benchmarks / "train_haptic" / "reproduction" / "head.tsv", 30.0, 99.0)
    bench(benchmarks / "train_haptic" / "ablation" / "head.tsv", 999.0, 99.0)  # another experiment
    (tmp_path / "time.txt").write_text(TIME_OUTPUT)
    (tmp_path / "cpu.log").write_text("1000 5.0 0\n1100 15.0 3\n")
    seed = work / "results" / "twin" / "phase1" / "vae" / "seed0"
    seed.mkdir(parents=True)
    (seed / "metrics.json").write_text(json.dumps({"best_epoch": 88, "epochs_run": 100, "test": {}}))

    summarise_run.main(
        [
            "--workdir",
            str(work),
            "--time",
            str(tmp_path / "time.txt"),
            "--commit",
            "abc1234",
            "--snakemake-cpu",
            str(tmp_path / "cpu.log"),
        ]
    )
    written = json.loads(capsys.readouterr().out)
    assert written["benchmark"] == "summarise_run" and written["commit"] == "abc1234"
    assert written["command"] == "snakemake --cores 2" and "abc1234" in written["about"]
    assert "versions" not in written["machine"] and written["machine"]["cores"] == 2 and written["versions"]
    record = written["numbers"]
    assert record["elapsed_s"] == 3724 and record["max_rss_mb"] == 1024
    assert record["job_seconds_by_rule"] == {"train_vision": 151, "train_haptic/head": 30}
    assert record["mean_load_by_rule"]["train_vision"] == 80.0
    assert record["benchmarked_jobs"] == 3
    assert record["snakemake_process_cpu_s"] == 15 and record["snakemake_process_share_of_a_core"] == 0.1
    assert record["phase1_epochs"] == {"vae/seed0": {"best_epoch": 88, "epochs_run": 100}}


def test_a_file_that_is_not_time_output_is_refused(tmp_path):
    (tmp_path / "time.txt").write_text("nothing here")
    with pytest.raises(SystemExit, match="time.txt: not the output of /usr/bin/time -v"):
        summarise_run.read_time_output(tmp_path / "time.txt")


LOG = """[Sun Dec 20 10:00:00 2026]
localrule simulate_sequences:
    output: data/raw/twin/sequences/test/cube
    jobid: 3

[Sun Dec 20 10:00:00 2026]
rule train_vision:
    output: results/twin/phase1/seed0
    jobid: 7
    threads: 2

[Sun Dec 20 10:00:10 2026]
Finished jobid: 3 (Rule: simulate_sequences)
[Sun Dec 20 10:00:40 2026]
Finished jobid: 7 (Rule: train_vision)
[Sun Dec 20 10:00:40 2026]
localcheckpoint label_frames:
    jobid: 9

[Sun Dec 20 10:01:00 2026]
Finished jobid: 9 (Rule: label_frames)
"""


def test_core_use_comes_from_the_jobs_start_and_end_stamps():
    spans = summarise_run.job_spans(LOG)
    assert [(j["rule"], j["start"], j["end"], j["threads"]) for j in spans] == [
        ("simulate_sequences", 0, 10, 1),
        ("train_vision", 0, 40, 2),
        ("label_frames", 40, 60, 1),
    ]
    use = summarise_run.core_use(spans, cores=2)
    # 0-40 s: both cores held (3 threads asked, 2 cores); 40-60 s: one of two
    assert use == {
        "jobs_span_s": 60,
        "core_seconds_held": 100,
        "core_seconds_idle": 20,
        "idle_share": round(20 / 120, 3),
        "seconds_with_a_core_idle": 20,
    }


ODD_LOG = """[Sun Dec 20 10:00:00 2026]
rule train_vision:
    jobid: 7

[Sun Dec 20 10:00:05 2026]
Error in rule make_windows:
    jobid: 8
    output: results/windows.npz

[Sun Dec 20 10:00:09 2026]
Finished job 8.
[Sun Dec 20 10:00:10 2026]
Finished job 7.
"""


def test_an_error_block_names_no_job_and_snakemake_8_endings_are_read():
    spans = summarise_run.job_spans(ODD_LOG)
    assert [(j["rule"], j["start"], j["end"]) for j in spans] == [("train_vision", 0, 10)]


def test_the_record_a_run_replaces_goes_into_its_history(tmp_path, capsys):
    work = tmp_path / "run"
    bench(work / "results" / "twin" / "benchmarks" / "train_vision" / "vae" / "seed0.tsv", 100.0, 90.0)
    (tmp_path / "time.txt").write_text(TIME_OUTPUT)
    args = ["--workdir", str(work), "--time", str(tmp_path / "time.txt"), "--commit", "abc1234"]
    summarise_run.main(args)
    (tmp_path / "first.json").write_text(capsys.readouterr().out)
    summarise_run.main([*args[:-1], "def5678", "--previous", str(tmp_path / "first.json")])
    (tmp_path / "second.json").write_text(capsys.readouterr().out)
    summarise_run.main([*args[:-1], "0123abc", "--previous", str(tmp_path / "second.json")])
    third = json.loads(capsys.readouterr().out)
    assert third["commit"] == "0123abc"
    assert [earlier["commit"] for earlier in third["history"]] == ["def5678", "abc1234"]  # newest first
    assert "benchmark" not in third["history"][0] and third["history"][1]["numbers"]["elapsed_s"] == 3724
