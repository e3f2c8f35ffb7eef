"""benchmarks/scheduler_timers.py measures Snakemake's re-plan timers; this also tells when the pinned
Snakemake stops leaving a timer behind per finished job."""

from helpers.benchmarks import load_benchmark

timers = load_benchmark("scheduler_timers")


def test_each_finished_job_leaves_a_timer_thread_while_jobs_wait():
    quick = 12
    row = timers.measure(quick, "100/1s", long_s=3, measure_from=1, measure_for=1)
    # a process without the chains holds a handful of threads: the executor's, the benchmark timer's
    assert row["threads"] > quick
    assert row["quick_jobs"] == quick and 0 <= row["share_of_a_core_while_jobs_wait"] < 1
    assert 0 <= row["exit_after_last_job_s"] < 5


def test_the_workflows_single_timer_leaves_no_chains_and_no_exit_delay():
    quick = 12
    row = timers.measure(quick, "100/1s+single", long_s=3, measure_from=1, measure_for=1)
    assert row["single_replan_timer"] and row["threads"] < quick
    assert 0 <= row["exit_after_last_job_s"] < 5
