"""Where a flight's count error comes from: false tracks, people split into several ids, people
without an id of their own.

Tr-MAE says by how much the number of predicted ids misses the number of people; it does not
say why, and its causes cancel (a split person adds one, a person never tracked takes one
away). This breaks ``#predicted ids - #GT ids`` into three counts that add up to it exactly:

* ``false_ids``: predicted ids whose detections are mostly on nobody;
* ``split_ids``: for each person, the number of predicted ids that are mostly on them, less
  one (a track broken in the middle, a walker re-born every frame);
* ``lost_gt_ids``: people no predicted id is mostly on (never detected, seen too briefly to be
  confirmed, or absorbed into a neighbour's track).

so that ``pred_ids - gt_ids = false_ids + split_ids - lost_gt_ids``. Detections are matched to
people frame by frame as CLEAR-MOT matches them in TrackEval: each point drawn as a box of
``box_size`` pixels, one-to-one (Hungarian) on box IoU, pairs below ``threshold`` unmatched.
A predicted id is "mostly on" the person its rows are matched to most often (a tie goes to a
person over nobody, then to the lower GT id).
"""

from __future__ import annotations

from collections import Counter, defaultdict
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from dotloc.tracking.mot import BOX_SIZE, TrackSet

FALSE = -1


@dataclass(frozen=True)
class CountBreakdown:
    """One sequence's count error in parts (see the module docstring)."""

    gt_ids: int
    pred_ids: int
    false_ids: int
    split_ids: int
    lost_gt_ids: int

    def as_dict(self) -> dict[str, int]:
        return {"false_ids": self.false_ids, "split_ids": self.split_ids, "lost_gt_ids": self.lost_gt_ids}


def box_iou(a: np.ndarray, b: np.ndarray, box_size: float = BOX_SIZE) -> np.ndarray:
    """IoU of equal square boxes centred on points ``a`` (N, 2) and ``b`` (M, 2): (N, M)."""
    dx = np.clip(box_size - np.abs(a[:, None, 0] - b[None, :, 0]), 0.0, None)
    dy = np.clip(box_size - np.abs(a[:, None, 1] - b[None, :, 1]), 0.0, None)
    inter = dx * dy
    return inter / (2.0 * box_size * box_size - inter)


def frame_owners(gt: np.ndarray, pred: np.ndarray, threshold: float = 0.5, box_size: float = BOX_SIZE) -> np.ndarray:
    """For each row of ``pred`` (frame rows: frame, id, x, y, ...), the GT id it is matched
    to in this frame, or :data:`FALSE`."""
    owners = np.full(len(pred), FALSE, dtype=np.int64)
    if len(pred) == 0 or len(gt) == 0:
        return owners
    iou = box_iou(pred[:, 2:4], gt[:, 2:4], box_size)
    rows, cols = linear_sum_assignment(-iou)
    ok = iou[rows, cols] >= threshold - 1e-12
    owners[rows[ok]] = gt[cols[ok], 1].astype(np.int64)
    return owners


def count_breakdown(gt: TrackSet, pred: TrackSet, threshold: float = 0.5, box_size: float = BOX_SIZE) -> CountBreakdown:
    """The parts of ``pred.n_ids - gt.n_ids`` for one sequence."""
    votes: dict[int, Counter] = defaultdict(Counter)
    gt_frames, pred_frames = gt.by_frame(), pred.by_frame()
    for g, p in zip(gt_frames, pred_frames, strict=False):
        for pid, owner in zip(p[:, 1].astype(np.int64).tolist(), frame_owners(g, p, threshold, box_size).tolist(),
                              strict=True):
            votes[pid][owner] += 1
    for p in pred_frames[len(gt_frames):]:  # rows after the GT's last frame match nobody
        for pid in p[:, 1].astype(np.int64).tolist():
            votes[pid][FALSE] += 1
    owner_of = {pid: max(c.items(), key=lambda kv: (kv[1], kv[0] != FALSE, -kv[0]))[0] for pid, c in votes.items()}
    per_person = Counter(o for o in owner_of.values() if o != FALSE)
    gt_ids = set(gt.ids.tolist())
    return CountBreakdown(
        gt_ids=len(gt_ids),
        pred_ids=len(owner_of),
        false_ids=sum(1 for o in owner_of.values() if o == FALSE),
        split_ids=sum(n - 1 for n in per_person.values()),
        lost_gt_ids=len(gt_ids - set(per_person)),
    )
