"""Shared helpers of the entry scripts in ``src/``."""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable
from typing import TypeVar

import dotloc.training.resolvers  # noqa: F401  (registers ${dotloc.first:...} for the configs)
from dotloc.errors import DotlocError

T = TypeVar("T")
log = logging.getLogger("dotloc")


def run_task(task: Callable[[], T]) -> T:
    """Run ``task``; a :class:`DotlocError` (bad input or config) ends the program with its
    message and exit status 2 instead of a traceback."""
    try:
        return task()
    except DotlocError as err:
        log.error("%s", err)  # into the run's log file
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
