"""Data problems that are survived, not hidden: counted across loader workers and reported.

Clipped points and skipped samples happen inside DataLoader worker processes. Their counts live
in a small shared-memory tensor (one row per worker, so no two processes write the same cell),
which the DataModule sums and reports when a stage ends.
"""

from __future__ import annotations

import warnings

import torch
from torch.utils.data import get_worker_info

_FIELDS = ("skipped", "clipped_points", "clipped_files", "far_outside_warned")
_ROWS = 65  # row 0: the main process; rows 1..64: loader workers (wrapping beyond that)


class DataWarning(UserWarning):
    """A data problem that was handled (clipped, skipped) and is reported, never silently."""


def warn(message: str) -> None:
    """Emit a :class:`DataWarning` (shown in the main process and in loader workers alike)."""
    warnings.warn(message, DataWarning, stacklevel=3)


class IssueLog:
    """Counters of handled data problems, shared by the processes of one dataset's loader."""

    def __init__(self, name: str) -> None:
        self.name = name
        self._counts = torch.zeros(_ROWS, len(_FIELDS), dtype=torch.int64).share_memory_()

    @staticmethod
    def _row() -> int:
        info = get_worker_info()
        return 0 if info is None else 1 + info.id % (_ROWS - 1)

    def add(self, field: str, count: int = 1) -> None:
        """Add ``count`` to counter ``field`` (one of skipped, clipped_points, clipped_files)."""
        self._counts[self._row(), _FIELDS.index(field)] += int(count)

    def total(self, field: str) -> int:
        """The counter ``field`` summed over all processes."""
        return int(self._counts[:, _FIELDS.index(field)].sum())

    def first(self, field: str) -> bool:
        """True exactly once per process group (best effort across workers): for warn-once."""
        if self.total(field) > 0:
            return False
        self.add(field)
        return True

    def counts(self) -> dict[str, int]:
        """All counters summed over processes (the warn-once flag left out)."""
        return {f: self.total(f) for f in _FIELDS if f != "far_outside_warned"}

    def report(self) -> None:
        """Warn with the totals of everything that was clipped or skipped so far."""
        counts = self.counts()
        if counts["clipped_points"]:
            warn(
                f"{self.name}: {counts['clipped_points']} point(s) outside the frame in "
                f"{counts['clipped_files']} label file(s) were clipped to the frame"
            )
        if counts["skipped"]:
            warn(
                f"{self.name}: {counts['skipped']} sample(s) could not be read and were skipped "
                "(on_error=skip); each was named in a warning when it happened"
            )
