"""The single re-plan timer: one pending wake-up at a time, none lost, an earlier one still armed."""

import threading
import time

from xmodal.core.replan_timers import install_single_replan_timer


class Scheduler:  # the attributes of Snakemake's JobScheduler the patch relies on
    def __init__(self):
        self._open_jobs = threading.Semaphore(0)

    def _schedule_reevalutation(self, delay: float) -> None:
        raise AssertionError("replaced by the install")


def replan_threads() -> int:
    return sum(isinstance(t, threading.Timer) for t in threading.enumerate())


def test_one_pending_timer_and_the_wake_up_re_arms():
    assert install_single_replan_timer(Scheduler) and not install_single_replan_timer(Scheduler)
    scheduler, before = Scheduler(), replan_threads()
    for _ in range(50):  # fifty rounds with jobs waiting
        scheduler._schedule_reevalutation(0.3)
    assert replan_threads() - before == 1
    assert scheduler._open_jobs.acquire(timeout=2)  # the wake-up came
    scheduler._schedule_reevalutation(0.1)  # the round it woke arms the next one
    assert scheduler._open_jobs.acquire(timeout=2)


def test_an_earlier_wake_up_is_armed_beside_a_later_one():
    class Other(Scheduler):
        pass

    install_single_replan_timer(Other)
    scheduler = Other()
    scheduler._schedule_reevalutation(30)
    started = time.monotonic()
    scheduler._schedule_reevalutation(0.1)
    assert scheduler._open_jobs.acquire(timeout=5) and time.monotonic() - started < 5


def test_a_snakemake_without_the_method_is_left_alone():
    class Fixed:
        pass

    assert not install_single_replan_timer(Fixed) and not hasattr(Fixed, "_schedule_reevalutation")
