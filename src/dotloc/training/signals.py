"""SIGTERM and SIGINT end a training with the shell's status for the signal, recorded.

SLURM and Kubernetes send SIGTERM at a time limit or a preemption, Ctrl+C sends SIGINT. Left to
Lightning, SIGTERM ends the fit loop with exit status 0 and SIGINT with 1, so ``&&`` chains and
``afterok`` dependencies carry on as if the run had finished. Within :func:`ending_on_signals`
either signal raises :class:`Interrupted` (a ``KeyboardInterrupt``: Lightning's callbacks see it
in ``on_exception``, and :class:`~dotloc.training.records.RunRecord` writes run.json
``status: interrupted`` with the signal's name), and the program ends with exit status
128 + the signal number (143 for SIGTERM, 130 for SIGINT) and a message naming the command that
continues the run.
"""

from __future__ import annotations

import logging
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

log = logging.getLogger("dotloc")

#: The signals that end a training this way.
SIGNALS = (signal.SIGTERM, signal.SIGINT)


class Interrupted(KeyboardInterrupt):
    """A training ended by ``signum``; ``exit_status`` is the shell's 128 + ``signum``."""

    def __init__(self, signum: int) -> None:
        self.signum = int(signum)
        self.signal_name = signal.Signals(signum).name
        super().__init__(f"interrupted by {self.signal_name}")

    @property
    def exit_status(self) -> int:
        """128 + the signal number, what a shell reports for a process the signal ended."""
        return 128 + self.signum


@contextmanager
def ending_on_signals(run_dir: str | Path) -> Iterator[None]:
    """Within the block SIGTERM and SIGINT raise :class:`Interrupted`; leaving it through one
    prints ``error: ...`` naming the signal and the ``resume=`` command, and exits with
    128 + the signal number. Outside the main thread (no signal handlers there) it does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[Interrupted] = []

    def handler(signum: int, frame: object) -> None:
        if received:  # ending already: a second signal must not break the clean-up
            return
        received.append(Interrupted(signum))
        raise received[0]

    previous = {s: signal.signal(s, handler) for s in SIGNALS}
    try:
        yield
    except (KeyboardInterrupt, SystemExit):  # Lightning turns a KeyboardInterrupt into exit(1)
        if not received:
            raise
        interrupted = received[0]
        message = (
            f"training interrupted by {interrupted.signal_name}; {Path(run_dir) / 'run.json'} "
            f"records status 'interrupted'. Continue it with: python src/train.py "
            f"resume={run_dir}"
        )
        log.error("%s", message)
        print(f"error: {message}", file=sys.stderr)
        raise SystemExit(interrupted.exit_status) from None
    finally:
        for signum, old in previous.items():
            signal.signal(signum, old)
