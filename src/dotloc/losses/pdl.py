"""The PDL loss (Point Distance-aware Localisation) with deep supervision.

Main head: ``w_neg * L_neg + w_obj * L_obj + w_reg * L_reg``; the coarser heads add their
focal term ``L_neg`` only, weighted 0.5 and 0.25 (``head_weights``).

``L_obj`` and ``L_reg`` act on the points extracted from the main head (warm-up threshold
``min(0.1 + epoch / 25, 0.2)``): each prediction is scored against each ground-truth point by
``s = sigmoid(2.5 - distance)`` (image pixels), candidate pairs with ``s >= 0.5`` are matched
greedily one-to-one by descending score, ``L_obj`` is the BCE of each prediction's logit against
matched (1) / unmatched (0), and ``L_reg`` the mean of ``1 - s`` over predictions (1 for
unmatched ones). An image without predictions or without ground truth adds 1 to each. Both
are averaged over the batch. As in the authors' code the coordinates come from ``argwhere``, so
``L_reg`` carries no gradient; :mod:`dotloc.losses.offset` adds a term that does train
localisation.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
import torch.nn.functional as F
from torch import nn

from dotloc.errors import ConfigError
from dotloc.losses.focal import penalty_reduced_focal_loss
from dotloc.losses.offset import offset_l1_loss
from dotloc.matching import greedy_match, radius_pairs
from dotloc.point_extraction import find_peaks


def warmup_threshold(epoch: int, start: float = 0.1, epochs: float = 25.0, final: float = 0.2) -> float:
    """The extraction threshold while training: ``min(start + epoch / epochs, final)``."""
    return min(start + epoch / epochs, final)


MATCH_OFFSETS = ("corner", "center")


def resolve_match_offset(match_offset: str | None, point_offset: float | None, factor: int) -> float:
    """The offset L_obj adds to a cell's corner: 0 for ``corner``, f / 2 for ``center``, or
    ``point_offset`` itself (default 0, the authors')."""
    if match_offset is None:
        return 0.0 if point_offset is None else float(point_offset)
    if point_offset is not None:
        raise ConfigError("loss.match_offset and loss.point_offset both set: give one of the two.")
    if match_offset not in MATCH_OFFSETS:
        raise ConfigError(f"loss.match_offset={match_offset!r}: choose corner (the authors') or center.")
    return 0.0 if match_offset == "corner" else factor / 2.0


class PDLLoss(nn.Module):
    """PDL loss over the deep-supervision outputs of :class:`~dotloc.models.DotNet`.

    Args:
        factor: image pixels per mask cell (the network's reduction factor f).
        w_neg, w_obj, w_reg: weights of the main head's terms (0.25, 1, 2).
        head_weights: weights of the heads, finest first (1, 0.5, 0.25).
        aux_neg_weight: weight of L_neg inside each coarser head's loss.
        alpha, beta: focal-loss exponents (2, 4).
        score_offset: the 2.5 of ``sigmoid(2.5 - d)``; pairs with score >= ``match_score``
            (0.5, i.e. d <= 2.5 px) are candidates.
        warmup: (start, epochs, final) of the extraction threshold schedule.
        kernel: peak max-pool window.
        point_offset: added to extracted coordinates (0 as in the authors' code).
        match_offset: where L_obj places a peak of cell (row, col) when matching it to heads:
            ``"corner"`` (col * f, row * f; the authors' code and the paper configs) or
            ``"center"`` (col * f + f / 2: the middle of the cell the Gaussian target of a
            head at x is drawn on, ``floor(x / f)``, with pixel coordinates continuous, pixel i
            spanning [i, i + 1)). At f = 4 a head's own target cell is more than 2.5 px from
            its corner for most float labels, so corner matching pushes peaks toward the cell
            whose corner is nearest. Sets ``point_offset``; give one of the two.
        offset_weight: weight of the offset head's L1 term (:mod:`dotloc.losses.offset`); 0 (the
            paper) leaves it out.
        subpixel: the targets are sub-pixel (:func:`dotloc.targets.gaussian_targets`), which
            decides the cells the offset term looks at.
    """

    #: Heads are read through a sigmoid at inference (:func:`dotloc.point_extraction.activate`).
    readout = "sigmoid"

    def __init__(
        self,
        factor: int = 4,
        w_neg: float = 0.25,
        w_obj: float = 1.0,
        w_reg: float = 2.0,
        head_weights: Sequence[float] = (1.0, 0.5, 0.25),
        aux_neg_weight: float = 1.0,
        alpha: float = 2.0,
        beta: float = 4.0,
        score_offset: float = 2.5,
        match_score: float = 0.5,
        warmup: Sequence[float] = (0.1, 25.0, 0.2),
        kernel: int = 3,
        point_offset: float | None = None,
        offset_weight: float = 0.0,
        subpixel: bool = False,
        match_offset: str | None = None,
    ) -> None:
        super().__init__()
        point_offset = resolve_match_offset(match_offset, point_offset, factor)
        self.factor = factor
        self.w_neg, self.w_obj, self.w_reg = w_neg, w_obj, w_reg
        self.head_weights = tuple(float(w) for w in head_weights)
        self.aux_neg_weight = aux_neg_weight
        self.alpha, self.beta = alpha, beta
        self.score_offset, self.match_score = score_offset, match_score
        self.warmup = tuple(float(v) for v in warmup)
        self.kernel = kernel
        self.point_offset = point_offset
        self.offset_weight = float(offset_weight)
        self.subpixel = bool(subpixel)

    @staticmethod
    def network_options(offset_weight: float = 0.0, **options: Any) -> dict[str, Any]:
        """Network settings these loss options need: the offset head when ``offset_weight > 0``."""
        return {"offset_head": True} if float(offset_weight or 0.0) > 0 else {}

    def match_radius(self) -> float:
        """Distance below which a prediction can match: s >= match_score <=> d <= radius."""
        logit = torch.logit(torch.tensor(self.match_score, dtype=torch.float64)).item()
        return self.score_offset - logit

    def point_terms(
        self, logits: torch.Tensor, gt_points: Sequence[torch.Tensor], threshold: float
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Batch means of L_obj and L_reg for main-head ``logits`` (B, 1, H, W)."""
        batch = logits.shape[0]
        peaks = find_peaks(torch.sigmoid(logits.detach().float()), threshold, self.kernel)
        obj = logits.new_zeros((), dtype=torch.float32)
        reg = logits.new_zeros((), dtype=torch.float32)
        radius = self.match_radius()
        for b in range(batch):
            sel = peaks.batch == b
            rows, cols = peaks.row[sel], peaks.col[sel]
            gt = gt_points[b]
            if rows.numel() == 0 or gt.shape[0] == 0:
                obj = obj + 1.0
                reg = reg + 1.0
                continue
            pred_xy = torch.stack([cols, rows], dim=1).float() * self.factor + self.point_offset
            i, j, d = radius_pairs(pred_xy, gt.to(pred_xy.device), radius)
            score = torch.sigmoid(self.score_offset - d)
            keep = score >= self.match_score
            i, j, score = i[keep], j[keep], score[keep]
            match_pred, _ = greedy_match(i, j, score, rows.numel(), gt.shape[0])
            matched = match_pred >= 0
            pred_score = torch.zeros(rows.numel(), device=pred_xy.device)
            # score of each prediction's own accepted pair
            accepted = match_pred[i] == j
            pred_score[i[accepted]] = score[accepted]
            point_logits = logits[b, 0, rows, cols].float()
            obj = obj + F.binary_cross_entropy_with_logits(point_logits, matched.float())
            reg = reg + torch.where(matched, 1.0 - pred_score, torch.ones_like(pred_score)).mean()
        return obj / batch, reg / batch

    def forward(
        self,
        outputs: Sequence[torch.Tensor],
        target: torch.Tensor,
        gt_points: Sequence[torch.Tensor],
        epoch: int = 0,
    ) -> dict[str, torch.Tensor]:
        """Loss and its parts for head ``outputs`` (finest first), ``target`` masks and points."""
        main = outputs[0]
        neg = penalty_reduced_focal_loss(main, target, self.alpha, self.beta)
        threshold = warmup_threshold(epoch, *self.warmup)
        obj, reg = self.point_terms(main, gt_points, threshold)
        total = self.head_weights[0] * (self.w_neg * neg + self.w_obj * obj + self.w_reg * reg)
        parts = {"neg": neg.detach(), "obj": obj.detach(), "reg": reg.detach()}
        for k, (out, weight) in enumerate(zip(outputs[1:], self.head_weights[1:]), start=1):
            aux = penalty_reduced_focal_loss(out, target, self.alpha, self.beta)
            total = total + weight * self.aux_neg_weight * aux
            parts[f"aux{k}"] = aux.detach()
        offsets = getattr(outputs, "offsets", None)
        if self.offset_weight > 0:
            if offsets is None:
                raise ConfigError("loss.offset_weight > 0 needs a network with an offset head (model.offset_head=true).")
            off = offset_l1_loss(offsets, gt_points, self.factor, self.subpixel)
            total = total + self.offset_weight * off
            parts["offset"] = off.detach()
        return {"loss": total, **parts}
