"""Ground truth of a dataset split for evaluation: the data readers' labels-only mode.

Scoring prediction files (``src/eval.py preds=DIR``) needs only the labels, and every mode of
``src/eval.py`` looks ground truth up here by image stem. The layouts are known in
:mod:`dotloc.data.registry` alone (:func:`~dotloc.data.registry.read_split_labels`): UP-COUNT
and the synthetic set read ``labels/<seq>/*.txt`` of the sequences ``<split>.txt`` lists,
DroneCrowd its ``GT_img*.mat`` files (official split or the authors' fold), ``points_csv`` its
``points.csv``.

Points are kept as labelled, also those outside the frame: the toolkit scores against the
labels unclipped, and so does every mode of ``src/eval.py`` (the training loader clips them to
the frame; the evaluation does not). With ``frame_size`` (w, h) such points are counted
(``n_outside``) and reported.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from dotloc.data.labels import clip_points
from dotloc.data.registry import DATASETS, read_split_labels

log = logging.getLogger(__name__)

__all__ = ["DATASETS", "SplitLabels", "count_outside", "split_ground_truth"]


@dataclass
class SplitLabels:
    """The labelled images of one split: image stem -> GT points and -> (sequence, frame)."""

    points: dict[str, np.ndarray] = field(default_factory=dict)
    keys: dict[str, tuple[str, int]] = field(default_factory=dict)
    n_outside: int = 0

    def __len__(self) -> int:
        return len(self.points)

    def parse(self, stem: str) -> tuple[str, int]:
        """(sequence, frame) of a labelled image stem."""
        return self.keys[stem]

    def add(self, stem: str, sequence: str, frame: int, points: np.ndarray) -> None:
        """Record one labelled image."""
        self.points[stem] = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        self.keys[stem] = (sequence, int(frame))


def split_ground_truth(
    dataset: str,
    root: str | os.PathLike,
    split: str = "test",
    fold: int | None = None,
    frame_size: Sequence[int] | None = None,
) -> SplitLabels:
    """The GT of ``split`` of ``dataset`` (a name of :data:`dotloc.data.DATASETS`) at ``root``.

    ``frame_size`` (w, h), when given, only counts the points outside the frame (``n_outside``).

    Raises:
        DataError: the root, the split file, a sequence's label folder or a label file is missing
            or malformed (the message names it).
        ConfigError: unknown dataset or split, or a fold for a dataset without folds.
    """
    labels = SplitLabels()
    for frame in read_split_labels(dataset, root, split, fold):
        labels.add(frame.stem, frame.sequence, frame.frame, frame.points)
    if frame_size is not None:
        labels.n_outside = count_outside(labels.points.values(), frame_size)
        if labels.n_outside:
            log.info(
                "%d GT point(s) lie outside the %dx%d frame; they are scored as labelled "
                "(the toolkit does not clip them).",
                labels.n_outside,
                *frame_size,
            )
    return labels


def count_outside(points: Iterable[np.ndarray], frame_size: Sequence[int]) -> int:
    """How many points lie outside ``[0, w - 1] x [0, h - 1]`` (what the loader would clip)."""
    width, height = (int(v) for v in frame_size)
    return sum(
        clip_points(np.asarray(p, np.float32).reshape(-1, 2), width, height)[1] for p in points
    )
