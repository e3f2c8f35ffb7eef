"""Logging and error handling shared by the workflow scripts; what the workflow says after a failure."""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from xmodal.core.errors import InputError, disk_full_line, is_disk_full


def setup(log_file: str | None = None) -> logging.Logger:
    """One line per event, to stderr and to the rule's log file."""
    handlers: list[logging.Handler] = [logging.StreamHandler(sys.stderr)]
    if log_file:
        handlers.append(logging.FileHandler(log_file, mode="w"))
    logging.basicConfig(
        level=logging.INFO, format="%(asctime)s %(name)s %(levelname)s %(message)s", handlers=handlers, force=True
    )
    return logging.getLogger("xmodal")


def run_step(log_file: str | None, step: Callable[[], object]) -> None:
    """Run a workflow step; bad input and a full disk end it with one clear line and exit status 1."""
    log = setup(log_file)
    try:
        step()
    except InputError as err:
        log.error("bad input: %s", err)
        sys.exit(1)
    except Exception as err:
        if is_disk_full(err):
            report_disk_full(log, err)
            sys.exit(1)
        log.exception("step failed")
        raise


def report_disk_full(log: logging.Logger, err: OSError) -> None:
    # the log file most likely lies on the full disk too: its failed write must not add a traceback of
    # its own (logging prints one to stderr), so the line still reaches stderr alone
    raise_exceptions, logging.raiseExceptions = logging.raiseExceptions, False
    try:
        log.error("%s", disk_full_line(err))
    finally:
        logging.raiseExceptions = raise_exceptions


def resume_hint(logs: str, configfiles: Sequence[Path | str] = ()) -> str:
    """What the workflow prints when a job failed (the Snakefile's onerror): where the logs are, and how to
    go on, both after a failed job and after a killed run (docs/cluster.md, "If a run was killed")."""
    config = ""
    if len(configfiles) == 1:  # the Makefile's CONFIG= takes one file
        config = f" CONFIG={_shown(Path(configfiles[0]))}"
    return (
        f"xmodal: a job failed; each job's log is under {logs}/ (the error above names the file).\n"
        "Fix the cause and run the same command again: the failed job's outputs were removed, so it reruns.\n"
        f"If a run was killed instead (SIGKILL, power loss): `make recover{config}` removes the stale lock and "
        "continues, redoing the jobs it left incomplete (docs/cluster.md, 'If a run was killed')."
    )


def _shown(path: Path) -> str:
    """A config file as the user typed it: relative to the working directory where it lies inside it."""
    return str(path.relative_to(Path.cwd())) if path.is_absolute() and path.is_relative_to(Path.cwd()) else str(path)
