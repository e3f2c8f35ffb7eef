"""One pending re-plan timer per Snakemake scheduler, instead of one more per finished job.

Snakemake 9.27 (and its main branch as of 9.25.2) ends every scheduling round in which a job waits by
starting a re-plan timer (``JobScheduler._schedule_reevalutation``), also when one is already
pending. Every finished job wakes one round of its own, so each leaves a chain of timers behind that
re-plans once per ``--max-jobs-per-timespan`` timespan for as long as jobs wait: after the paper
command's first 275 jobs the Snakemake process held 287 threads and spent most of its time starting
them (``benchmarks/results/scheduler_overhead.json``, ``scheduler_timers.json``).

A timer only wakes the scheduler so that it looks again once the rate limit has freed slots; one
pending wake-up that is due no later than the one asked for does the same, so a request is dropped
when such a timer is pending. The wake-up clears the pending mark before it releases the scheduler,
so the round it starts can arm the next one: no wake-up is lost. The timers are daemon threads, so a
pending one never holds the exit. The Snakefile installs this before any scheduling; it does nothing
on a Snakemake without the method (``tests/benchmarks/test_scheduler_timers.py`` tells when the
pinned Snakemake stops leaving timers behind, and this can go).
"""

from __future__ import annotations

import threading
import time

REPLAN_METHOD = "_schedule_reevalutation"  # Snakemake's own spelling
INSTALLED_MARK = "_xmodal_single_replan_timer"


def _schedule_single_reevaluation(self, delay: float) -> None:
    due = time.monotonic() + delay
    pending = getattr(self, "_xmodal_replan_due", None)
    if pending is not None and pending <= due:
        return
    self._xmodal_replan_due = due

    def wake() -> None:
        if getattr(self, "_xmodal_replan_due", None) == due:
            self._xmodal_replan_due = None  # before the release: the round it wakes may arm the next timer
        self._open_jobs.release()

    timer = threading.Timer(delay, wake)
    timer.daemon = True
    timer.start()


def install_single_replan_timer(scheduler_class: type | None = None) -> bool:
    """Make the scheduler keep one pending re-plan timer; True when installed by this call."""
    if scheduler_class is None:
        from snakemake.scheduling.job_scheduler import JobScheduler as scheduler_class
    if not hasattr(scheduler_class, REPLAN_METHOD) or getattr(scheduler_class, INSTALLED_MARK, False):
        return False
    setattr(scheduler_class, REPLAN_METHOD, _schedule_single_reevaluation)
    setattr(scheduler_class, INSTALLED_MARK, True)
    return True
