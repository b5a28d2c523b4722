"""A torchmetrics Metric for validation and test: L-mAP, L-AP, F1 at 5 px, counting errors.

Predictions and ground truth are kept as flat 1-D list states (``dist_reduce_fx="cat"``), so
torchmetrics gathers them across ranks with its own reductions (1-D states also survive its
empty-rank placeholder). Every update carries the dataset index of each sample; ``compute()``
keeps the first copy per index, so the samples a ``DistributedSampler`` repeats to even out the
ranks are counted once. ``compute()`` scores the frames with
:func:`dotloc.evaluation.scores.score`, as ``src/eval.py`` does, so the numbers and keys are
those of every other evaluation of the same frames.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import torch
from torchmetrics import Metric
from torchmetrics.utilities.data import dim_zero_cat

from dotloc.errors import ConfigError, DataError
from dotloc.evaluation.frames import Frame
from dotloc.evaluation.lap import DEFAULT_THRESHOLDS, MODES
from dotloc.evaluation.scores import F1_RADIUS, Scores, score

_STATES = ("pred_values", "pred_counts", "gt_values", "gt_counts", "sequence", "frame", "index", "sizes")

#: The old name of what :meth:`LocalizationMetrics.report` returns.
LocalizationReport = Scores


def _flat_long(values: Any, batch: int, name: str) -> torch.Tensor:
    t = torch.as_tensor(values).reshape(-1)
    if t.numel() != batch:
        raise DataError(
            f"update(): {name} holds {t.numel()} values for a batch of {batch} samples."
        )
    if t.is_floating_point() or t.is_complex():
        raise DataError(f"update(): {name} must be integer ids; got dtype {t.dtype}.")
    return t.long()


def _points(values: Any, columns: int, name: str) -> torch.Tensor:
    """A detached float64 (N, columns) tensor; (N, >columns) inputs keep their first columns."""
    t = torch.as_tensor(values).detach().to(torch.float64)
    if t.numel() == 0:
        return t.new_zeros((0, columns))
    if t.dim() != 2 or t.shape[1] < columns:
        raise DataError(f"update(): {name} must have shape (N, {columns}); got {tuple(t.shape)}.")
    t = t[:, :columns]
    if not torch.isfinite(t).all():
        raise DataError(f"update(): {name} holds NaN or inf values.")
    return t


class LocalizationMetrics(Metric):
    """L-mAP, L-AP@5/10/15/20, precision / recall / F1 at ``f1_radius`` px and MAE / RMSE / nMAE
    (per image, /(gt+1)).

    ``update(preds, gts, sequence, frame, index)``: ``preds`` a list of (N_i, 3) tensors (x, y,
    confidence in original frame pixels), ``gts`` a list of (M_i, 2) tensors, and (B,) integer
    tensors of sequence ids, frame ids and dataset indices. ``mode`` is the L-AP mode
    (``"toolkit"`` or ``"strict"``). ``compute()`` also returns AP at every threshold under
    ``"ap"`` unless ``per_threshold=False``; :meth:`ap_per_threshold` gives that dict alone and
    :meth:`report` the :class:`~dotloc.evaluation.scores.Scores` they were computed from.
    """

    full_state_update = False
    is_differentiable = False
    higher_is_better = None

    def __init__(
        self,
        mode: str = "toolkit",
        thresholds: Sequence[float] = DEFAULT_THRESHOLDS,
        f1_radius: float = F1_RADIUS,
        per_threshold: bool = True,
        **kwargs: Any,
    ) -> None:
        super().__init__(**kwargs)
        if mode not in MODES:
            raise ConfigError(f"Unknown L-AP mode {mode!r}; choose one of {MODES}.")
        if not f1_radius >= 0:
            raise ConfigError(f"f1_radius must be >= 0; got {f1_radius}.")
        self.mode = mode
        self.thresholds = tuple(thresholds)
        self.f1_radius = float(f1_radius)
        self.per_threshold = bool(per_threshold)
        for name in _STATES:
            self.add_state(name, default=[], dist_reduce_fx="cat")
        self._report: Scores | None = None

    def update(
        self,
        preds: Sequence[torch.Tensor],
        gts: Sequence[torch.Tensor],
        sequence: torch.Tensor,
        frame: torch.Tensor,
        index: torch.Tensor,
        sizes: torch.Tensor | None = None,
    ) -> None:
        """Add a batch of per-image predictions and ground truth; ``sizes`` (B, 2): each
        image's width and height in original pixels, kept in :meth:`frames` (0 = unknown)."""
        batch = len(preds)
        if len(gts) != batch:
            raise DataError(f"update(): {batch} prediction sets but {len(gts)} ground-truth sets.")
        seq = _flat_long(sequence, batch, "sequence")
        frm = _flat_long(frame, batch, "frame")
        idx = _flat_long(index, batch, "index")
        pred_parts, gt_parts, pred_n, gt_n = [], [], [], []
        for k, (p, g) in enumerate(zip(preds, gts)):
            p = _points(p, 3, f"preds[{k}]")
            g = _points(g, 2, f"gts[{k}]")
            pred_parts.append(p.reshape(-1))
            gt_parts.append(g.reshape(-1))
            pred_n.append(p.shape[0])
            gt_n.append(g.shape[0])
        if batch == 0:
            return
        device = self.device
        self.pred_values.append(torch.cat(pred_parts).to(device))
        self.gt_values.append(torch.cat(gt_parts).to(device))
        self.pred_counts.append(torch.tensor(pred_n, dtype=torch.long, device=device))
        self.gt_counts.append(torch.tensor(gt_n, dtype=torch.long, device=device))
        self.sequence.append(seq.to(device))
        self.frame.append(frm.to(device))
        self.index.append(idx.to(device))
        wh = torch.zeros((batch, 2), dtype=torch.long) if sizes is None else torch.as_tensor(sizes).long().reshape(batch, 2)
        self.sizes.append(wh.reshape(-1).to(device))

    def _state_array(self, name: str, dtype: type) -> np.ndarray:
        value = getattr(self, name)
        if isinstance(value, list):
            if not value:
                return np.zeros(0, dtype=dtype)
            value = dim_zero_cat(value)
        return value.detach().cpu().numpy().astype(dtype, copy=False).reshape(-1)

    def frames(self) -> list[Frame]:
        """The accumulated samples as :class:`Frame` records, one per dataset index, in index
        order."""
        pred_values = self._state_array("pred_values", np.float64)
        gt_values = self._state_array("gt_values", np.float64)
        pred_n = self._state_array("pred_counts", np.int64)
        gt_n = self._state_array("gt_counts", np.int64)
        seq = self._state_array("sequence", np.int64)
        frm = self._state_array("frame", np.int64)
        idx = self._state_array("index", np.int64)
        sizes = self._state_array("sizes", np.int64).reshape(-1, 2)
        if not (len(pred_n) == len(gt_n) == len(seq) == len(frm) == len(idx) == len(sizes)):
            raise DataError(
                "LocalizationMetrics states are inconsistent (different sample counts)."
            )
        if 3 * pred_n.sum() != len(pred_values) or 2 * gt_n.sum() != len(gt_values):
            raise DataError(
                "LocalizationMetrics states are inconsistent (point counts do not add up)."
            )
        pred_off = np.concatenate(([0], np.cumsum(pred_n))) * 3
        gt_off = np.concatenate(([0], np.cumsum(gt_n))) * 2
        # in dataset-index order, whatever order the ranks' states were gathered in, so that
        # one process and DDP score the same frames in the same order
        _, first = np.unique(idx, return_index=True)
        out = []
        for k in first:
            out.append(
                Frame(
                    int(seq[k]),
                    int(frm[k]),
                    gt_values[gt_off[k] : gt_off[k + 1]].reshape(-1, 2),
                    pred_values[pred_off[k] : pred_off[k + 1]].reshape(-1, 3),
                    image_size=(int(sizes[k, 0]), int(sizes[k, 1])) if sizes[k].min() > 0 else None,
                    name=f"dataset index {int(idx[k])}",
                )
            )
        return out

    def compute(self) -> dict[str, Any]:
        """Every registered metric (:mod:`dotloc.evaluation.scores`) as a Python float: ``lmap``,
        ``ap@5/10/15/20``, ``f1@5``, ``precision@5``, ``recall@5``, ``mae``, ``rmse``,
        ``nmae``, ``n_images``, ``n_gt``, ``n_pred`` (F1 keys named after ``f1_radius``), and,
        with ``per_threshold=True``, ``ap``: {threshold: AP} at every configured threshold (the
        one entry that is not a float; skip it when logging)."""
        self._report = score(self.frames(), self.thresholds, self.mode, self.f1_radius)
        return self._report.values(per_threshold=self.per_threshold)

    def report(self) -> Scores:
        """The :class:`~dotloc.evaluation.scores.Scores` of the last :meth:`compute` (running it
        if needed): L-AP, F1 counts, counting errors and the frames."""
        self.compute()
        if self._report is None:  # compute() was served from torchmetrics' cache of a copy
            raise DataError("No LocalizationMetrics report is available; call update() first.")
        return self._report

    def ap_per_threshold(self) -> dict[float, float]:
        """AP (percent) at every configured threshold (1..25 by default)."""
        lap = self.report().lap
        return {t: lap.ap_at(t) for t in self.thresholds}

    def reset(self) -> None:
        """Clear the states and the last report."""
        super().reset()
        self._report = None
