"""Logging filters of the programs' console, so that each log line is printed once.

The ``lightning`` package gives its logger a console handler of its own when it is imported
(``INFO: ...`` on standard error), and its records also reach the root logger, whose console
handler Hydra configures (standard output): every Lightning line would be printed twice.
``conf/hydra/default.yaml`` puts :class:`ConsoleOnce` on Hydra's console handler: it leaves
Lightning's lines to Lightning's own handler (the run's log file still gets them through the
root logger), and it drops records logged with ``extra={"console": False}`` (a message the
program prints itself, such as the final ``error: ...`` line, kept in the log file only).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

#: Loggers that print on the console through a handler of their own.
OWN_CONSOLE = ("lightning",)


class ConsoleOnce(logging.Filter):
    """Drops the records that another handler prints on the console already: those of the
    loggers ``names`` (and their children) and those with ``console=False``."""

    def __init__(self, names: Sequence[str] = OWN_CONSOLE) -> None:
        super().__init__()
        self.names = tuple(names)

    def filter(self, record: logging.LogRecord) -> bool:
        """False for a record to leave out of this handler's output."""
        if getattr(record, "console", True) is False:
            return False
        return not any(record.name == n or record.name.startswith(n + ".") for n in self.names)
