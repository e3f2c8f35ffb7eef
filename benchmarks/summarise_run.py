"""Summarise one timed workflow run as a JSON record (benchmarks/results/default_run.json and the like).

Reads the run's `/usr/bin/time -v` output (wall time, peak RSS) and the rules' benchmark files under
`<workdir>/results/<dataset>/benchmarks/` (wall seconds and mean load of every job), and optionally a
log of the Snakemake process's own CPU seconds, lines "<unix time> <cpu seconds> <jobs done>" as this
sampler writes them every 30 s while the run goes (PID: the Snakemake process, not /usr/bin/time):

    while kill -0 $PID; do echo "$(date +%s) $(awk '{print ($14+$15)/100}' /proc/$PID/stat) \
        $(grep -c 'Finished job' run.log)"; sleep 30; done > cpu.log

Job-seconds are summed per rule; phase-2 training is split per strategy of the given experiment. Run:

    python benchmarks/summarise_run.py --workdir /tmp/fresh --time time.txt --commit abc1234 \
        [--snakemake-cpu cpu.log] [--log run.log] [--experiment reproduction] [--about "..."] \
        [--previous benchmarks/results/default_run.json] > record.json

With --log, the Snakemake log's job start and end stamps give how busy the cores were: core-seconds
held by the jobs' threads and left idle, and the seconds in which a core was idle. With --previous, the
record this one replaces goes into its history (benchmarks/record.py), with the history it had.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import pandas as pd
from record import build_record, dumps, read_record

from xmodal.sim.digests import machine


def read_time_output(path: Path) -> dict:
    """Wall seconds and peak RSS (MB) from GNU time's verbose output."""
    text = path.read_text()
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", text)
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    if wall is None or rss is None:
        raise SystemExit(f"{path}: not the output of /usr/bin/time -v")
    seconds = 0.0
    for part in wall.group(1).split(":"):
        seconds = seconds * 60 + float(part)
    return {"elapsed_s": round(seconds), "max_rss_mb": round(int(rss.group(1)) / 1024)}


def job_seconds(benchmarks: list[Path], experiment: str) -> tuple[dict, dict, int]:
    """Wall seconds and the mean load of each rule's jobs over the datasets' benchmark folders (phase-2
    training per strategy)."""
    seconds: dict[str, float] = {}
    load: dict[str, list[float]] = {}
    count = 0
    for tsv, folder in sorted((t, b) for b in benchmarks for t in b.rglob("*.tsv")):
        parts = tsv.relative_to(folder).with_suffix("").parts
        rule = parts[0]
        if rule == "train_haptic":
            if parts[1] != experiment:
                continue
            rule = f"train_haptic/{parts[2]}"
        row = pd.read_csv(tsv, sep="\t").iloc[-1]
        seconds[rule] = seconds.get(rule, 0.0) + float(row["s"])
        load.setdefault(rule, []).append(float(row["mean_load"]))
        count += 1
    order = sorted(seconds, key=seconds.get, reverse=True)
    return (
        {r: round(seconds[r]) for r in order},
        {r: round(sum(load[r]) / len(load[r]), 1) for r in order},
        count,
    )


def snakemake_cpu(path: Path) -> dict:
    """The Snakemake process's own CPU seconds: total, and the share of a core it used."""
    rows = [line.split() for line in path.read_text().splitlines() if line.strip()]
    (t0, c0, _), (t1, c1, _) = rows[0], rows[-1]
    share = (float(c1) - float(c0)) / (float(t1) - float(t0))
    return {"snakemake_process_cpu_s": round(float(c1)), "snakemake_process_share_of_a_core": round(share, 3)}


STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
STARTED = re.compile(r"^(?:local)?(?:rule|checkpoint) (\w+):$")
JOBID = re.compile(r"^\s+jobid: (\d+)$")
THREADS = re.compile(r"^\s+threads: (\d+)$")
FINISHED = re.compile(r"^Finished (?:jobid: |job )(\d+)")  # Snakemake 9, and 8's "Finished job N."


def job_spans(log: str) -> list[dict]:
    """Each finished job's rule, threads and start and end (seconds from the first job's start) from a
    Snakemake log: a job starts at the time stamp before its 'rule NAME:' block, whose indented
    lines name its jobid and threads, and ends at the stamp before its 'Finished jobid: N' (1 s
    resolution). Other blocks ('Error in rule', messages) name no job; failed jobs are left out."""
    stamp, block, jobs = None, None, {}
    for line in log.splitlines():
        if match := STAMP.match(line):
            stamp, block = pd.Timestamp(match.group(1)), None
        elif (match := STARTED.match(line)) and stamp is not None:
            block = {"rule": match.group(1), "start": stamp, "threads": 1}
        elif block is not None and line[:1] in (" ", "\t"):
            if match := JOBID.match(line):
                jobs[int(match.group(1))] = block
            elif match := THREADS.match(line):
                block["threads"] = int(match.group(1))
        else:
            block = None  # a line outside a job's block ends it
            if (match := FINISHED.match(line)) and stamp is not None and int(match.group(1)) in jobs:
                jobs[int(match.group(1))]["end"] = stamp
    done = [job for job in jobs.values() if "end" in job]
    if not done:
        return []
    t0 = min(job["start"] for job in done)
    return [
        {**job, "start": (job["start"] - t0).total_seconds(), "end": (job["end"] - t0).total_seconds()} for job in done
    ]


def core_use(spans: list[dict], cores: int) -> dict:
    """How busy the cores were between the first job's start and the last one's end: core-seconds the
    jobs' threads held and left idle, and the seconds in which at least one core was idle."""
    if not spans:
        return {}
    end = max(job["end"] for job in spans)
    edges = sorted({0.0, end, *(job["start"] for job in spans), *(job["end"] for job in spans)})
    busy = idle = part_idle = 0.0
    for a, b in zip(edges, edges[1:]):
        held = min(cores, sum(job["threads"] for job in spans if job["start"] <= a and job["end"] >= b))
        busy += held * (b - a)
        idle += (cores - held) * (b - a)
        part_idle += (b - a) if held < cores else 0.0
    return {
        "jobs_span_s": round(end),
        "core_seconds_held": round(busy),
        "core_seconds_idle": round(idle),
        "idle_share": round(idle / (cores * end), 3) if end else 0.0,
        "seconds_with_a_core_idle": round(part_idle),
    }


def run_machine(workdir: Path, dataset: str) -> dict:
    """The machine as the run's own digest job recorded it (with the code-path pins that the jobs ran
    under, which this process, outside Snakemake, does not have); else this process's view of it."""
    record = workdir / "results" / dataset / "data_checks" / "twin_digests.json"
    if record.is_file():
        return json.loads(record.read_text())["machine"]
    return {**machine(), "pins": "not recorded: the run wrote no twin_digests.json"}


def phase1_epochs(workdir: Path, dataset: str) -> dict:
    """Each phase-1 seed's best epoch and epochs run, from its metrics.json: whether the budget binds."""
    found = {}
    for path in sorted((workdir / "results" / dataset / "phase1").glob("*/seed*/metrics.json")):
        metrics = json.loads(path.read_text())
        found[f"{path.parent.parent.name}/{path.parent.name}"] = {
            "best_epoch": metrics["best_epoch"],
            "epochs_run": metrics["epochs_run"],
        }
    return found


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workdir", type=Path, required=True, help="the checkout the run ran in")
    parser.add_argument("--time", type=Path, required=True, help="/usr/bin/time -v output of the run")
    parser.add_argument("--commit", required=True)
    parser.add_argument("--dataset", nargs="+", default=["twin"], help="the datasets whose jobs the run made")
    parser.add_argument("--experiment", default="reproduction", help="whose phase-2 jobs to split per strategy")
    parser.add_argument("--snakemake-cpu", type=Path, help="sampler log of the Snakemake process's CPU seconds")
    parser.add_argument("--log", type=Path, help="the run's Snakemake log: how busy the cores were")
    parser.add_argument("--cores", type=int, default=2, help="the run's --cores (as in --command)")
    parser.add_argument("--command", default="snakemake --cores 2")
    parser.add_argument("--about", help="what ran and how (default: a sentence naming the command and commit)")
    parser.add_argument("--previous", type=Path, help="the record this one replaces: kept in its history")
    args = parser.parse_args(argv)

    folders = [args.workdir / "results" / d / "benchmarks" for d in args.dataset]
    by_rule, mean_load, jobs = job_seconds(folders, args.experiment)
    numbers = {
        **read_time_output(args.time),
        "benchmarked_jobs": jobs,
        "job_seconds_total": sum(by_rule.values()),
        "job_seconds_by_rule": by_rule,
        "mean_load_by_rule": mean_load,
    }
    epochs = phase1_epochs(args.workdir, args.dataset[0])
    if epochs:
        numbers["phase1_epochs"] = epochs
    if args.snakemake_cpu:
        numbers.update(snakemake_cpu(args.snakemake_cpu))
    if args.log:
        spans = job_spans(args.log.read_text())
        if not spans:
            raise SystemExit(f"{args.log}: no job start and end in it (not a Snakemake log?)")
        numbers["cores"] = core_use(spans, args.cores)
    about = args.about or (
        f"The workflow run `{args.command}` from a checkout of {args.commit}, timed with /usr/bin/time -v; job-seconds"
        " and mean load per rule from the rules' benchmark files (benchmarks/summarise_run.py)."
    )
    optional = {}
    if args.previous:
        previous = read_record(args.previous)
        earlier = {k: v for k, v in previous.items() if k not in ("benchmark", "history")}
        optional["history"] = [earlier, *previous.get("history", [])]
    record = build_record(
        "summarise_run",
        numbers,
        about=about,
        command=args.command,
        commit=args.commit,
        machine={**run_machine(args.workdir, args.dataset[0]), "cores": args.cores},
        **optional,
    )
    sys.stdout.write(dumps(record))


if __name__ == "__main__":
    main()
