"""What the Snakemake process costs while its jobs run, after many jobs have finished: a toy workflow
of N one-second-or-less jobs, then a long job with more jobs waiting for the one core.

    python benchmarks/scheduler_timers.py [--quick-jobs 10 60 240] [--settings 100/1s 100/10s 100/1s+single]

Snakemake (9.27, and its main branch as of 9.25.2) ends every scheduling round in which a job
waits with a new re-plan timer (JobScheduler._schedule_reevalutation, one thread each), also when a
timer is already pending. Every finished job wakes one extra round, so each leaves a timer chain
behind that re-plans once per `--max-jobs-per-timespan` timespan for as long as jobs wait: after N
jobs, about N re-plans per timespan, each statting every waiting job's inputs.

Counts the Snakemake process's threads and its CPU time over the first long job's middle, and how long
it outlives its last job, per setting: a timespan, and `+single` for the workflow's single pending
timer (xmodal.core.replan_timers, installed by the Snakefile). Writes JSON (default
benchmarks/new/scheduler_timers.json).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import snakemake
from record import this_command, write_record

from xmodal.sim.digests import machine

ROOT = Path(__file__).resolve().parents[1]
LONG_S = 25
MEASURE_FROM_S, MEASURE_FOR_S = 5, 15  # seconds into the first long job, and for how long
SNAKEFILE = """
rule all:
    input: expand("out/long{{i}}", i=range(2))
rule quick:
    output: "out/quick{{i}}"
    shell: "touch {{output}}"
rule long:
    input: expand("out/quick{{i}}", i=range({quick}))
    output: "out/long{{i}}"
    shell: "sleep {long}; touch {{output}}"
"""
SINGLE_TIMER = """
from xmodal.core.replan_timers import install_single_replan_timer
install_single_replan_timer()
"""


def cpu_ticks(pid: int) -> int:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])  # utime + stime


def measure(
    quick: int,
    setting: str,
    long_s: int = LONG_S,
    measure_from: float = MEASURE_FROM_S,
    measure_for: float = MEASURE_FOR_S,
) -> dict:
    workdir = Path(tempfile.mkdtemp(prefix="scheduler_timers_"))
    try:
        timespan, single = setting.removesuffix("+single"), setting.endswith("+single")
        snakefile = (SINGLE_TIMER if single else "") + SNAKEFILE.format(quick=quick, long=long_s)
        (workdir / "Snakefile").write_text(snakefile)
        command = [sys.executable, "-m", "snakemake", "--cores", "1", "--quiet", "all"]
        command += ["--max-jobs-per-timespan", timespan]
        proc = subprocess.Popen(command, cwd=workdir, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        while not (workdir / f"out/quick{quick - 1}").exists() or len(list((workdir / "out").iterdir())) < quick:
            time.sleep(0.2)
        time.sleep(measure_from)
        start, threads = cpu_ticks(proc.pid), len(os.listdir(f"/proc/{proc.pid}/task"))
        time.sleep(measure_for)
        used = (cpu_ticks(proc.pid) - start) / os.sysconf("SC_CLK_TCK")
        while not all((workdir / f"out/long{i}").exists() for i in range(2)):  # in either order
            time.sleep(0.05)
        done = time.perf_counter()
        proc.wait()
        return {
            "quick_jobs": quick,
            "max_jobs_per_timespan": timespan,
            "single_replan_timer": single,
            "threads": threads,
            "share_of_a_core_while_jobs_wait": round(used / measure_for, 3),
            # a pending timer's thread holds the interpreter's exit until it fires
            "exit_after_last_job_s": round(time.perf_counter() - done, 1),
        }
    finally:
        shutil.rmtree(workdir)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick-jobs", type=int, nargs="+", default=[10, 60, 240])
    parser.add_argument("--settings", nargs="+", default=["100/1s", "100/10s", "100/1s+single"])
    parser.add_argument("--out", default=str(ROOT / "benchmarks/new/scheduler_timers.json"))
    args = parser.parse_args()
    rows = []
    for setting in args.settings:
        for quick in args.quick_jobs:
            rows.append(measure(quick, setting))
            print(json.dumps(rows[-1]), flush=True)
    numbers = {
        "long_job_s": LONG_S,
        "measured": f"{MEASURE_FOR_S} s from {MEASURE_FROM_S} s into the first long job, the second waiting",
        "rows": rows,
    }
    write_record(
        args.out,
        "scheduler_timers",
        numbers,
        about=" ".join(" ".join(__doc__.split("\n\n")[i].split()) for i in (0, 2)),  # what, and why
        command=this_command("scheduler_timers"),
        machine={**machine(), "cores": os.cpu_count()},  # its versions go under versions
        versions={"snakemake": snakemake.__version__, "python": platform.python_version()},
    )


if __name__ == "__main__":
    main()
