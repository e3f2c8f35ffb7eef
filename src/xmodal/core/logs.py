"""Logging and error handling shared by the workflow scripts."""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable

from xmodal.core.errors import InputError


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
    """Run a workflow step; bad input ends it with one clear line and exit status 1."""
    log = setup(log_file)
    try:
        step()
    except InputError as err:
        log.error("bad input: %s", err)
        sys.exit(1)
    except Exception:
        log.exception("step failed")
        raise
