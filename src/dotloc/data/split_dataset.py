"""One split of a dataset layout as raw samples: the body every image reader shares.

A layout's reader (``upcount.py``, ``dronecrowd.py``, ``points_csv.py``) lists a split's frames
as :class:`~dotloc.data.frames.FrameRecord` s, sorted, with its problems reported. What follows
is the same for every layout and lives here (:class:`SplitDataset`): keep every
``every_nth`` frame, then the first ``max_samples``, number the sequences of the frames kept,
and read them through :class:`~dotloc.data.frames.FrameDataset` with the layout's label reader.
The options of that body and of the frame reader are one :class:`ReadOptions`, which the data
module builds once and every reader takes.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dotloc.data.frames import FrameDataset, FrameRecord, number_sequences
from dotloc.data.issues import IssueLog
from dotloc.errors import ConfigError


def check_every_nth(every_nth: Any) -> None:
    """Refuse an ``every_nth`` that is not an integer >= 1 (``data.train_every_nth``)."""
    if not isinstance(every_nth, int) or every_nth < 1:
        raise ConfigError(f"data.train_every_nth: got {every_nth!r}; use an integer >= 1")


@dataclass(frozen=True)
class ReadOptions:
    """What the data module passes every image reader (see :class:`~dotloc.data.DotDataModule`).

    ``fold``: the authors' fold of a set that has them (DroneCrowd); ``every_nth`` and
    ``max_samples``: which frames are kept (:func:`keep_frames`); ``frame_size``,
    ``on_size_mismatch`` and ``issues``: as :class:`~dotloc.data.frames.FrameDataset` takes
    them; ``on_error``: ``raise`` for a broken entry of the layout, or ``skip`` it with a
    warning.

    Raises:
        ConfigError: ``every_nth`` is not an integer >= 1.
    """

    fold: int | None = None
    every_nth: int = 1
    frame_size: tuple[int, int] | None = None
    on_size_mismatch: str = "raise"
    on_error: str = "raise"
    max_samples: int | None = None
    issues: IssueLog | None = None

    def __post_init__(self) -> None:
        check_every_nth(self.every_nth)

    @classmethod
    def of(cls, options: ReadOptions | None, fields: Mapping[str, Any]) -> ReadOptions:
        """``options`` (default: all defaults) with ``fields`` set by name."""
        return dataclasses.replace(options or cls(), **fields)


def keep_frames(
    records: Sequence[FrameRecord], every_nth: int = 1, max_samples: int | None = None
) -> list[FrameRecord]:
    """Every ``every_nth`` record of the sorted list, then the first ``max_samples`` of those,
    their sequences numbered anew (:func:`~dotloc.data.frames.number_sequences`)."""
    check_every_nth(every_nth)
    kept = list(records)[::every_nth]
    if max_samples is not None:
        kept = kept[: int(max_samples)]
    return number_sequences(kept)


class SplitDataset(FrameDataset):
    """The frames a layout's reader listed, kept and read as :class:`ReadOptions` say.

    Args:
        records: the split's frames, sorted, as the layout lists them.
        read_labels: label file -> (N, 2) points (raises DataError naming file and line).
        name: for messages, e.g. ``"upcount/train"``.
        options: every_nth, max_samples, frame_size, on_size_mismatch and issues.
    """

    def __init__(
        self,
        records: Sequence[FrameRecord],
        read_labels: Callable[[Path], np.ndarray],
        name: str,
        options: ReadOptions,
    ) -> None:
        super().__init__(
            keep_frames(records, options.every_nth, options.max_samples),
            read_labels,
            name,
            options.frame_size,
            options.on_size_mismatch,
            options.issues,
        )
