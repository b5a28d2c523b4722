"""CenterNet's penalty-reduced focal loss on a Gaussian target mask (the PDL's L_neg)."""

from __future__ import annotations

import torch

EPS = 1e-4


def penalty_reduced_focal_loss(
    logits: torch.Tensor, target: torch.Tensor, alpha: float = 2.0, beta: float = 4.0
) -> torch.Tensor:
    """Focal loss of ``sigmoid(logits)`` against ``target`` (Law and Deng 2018; Zhou et al. 2019).

    Positives are the cells where ``target == 1``; negatives near a positive are down-weighted
    by ``(1 - target) ** beta``. The sum is divided by the number of positives in the batch; with
    none, the negative term alone is returned. The sigmoid is clamped to [1e-4, 1 - 1e-4] as in
    CenterNet, and everything is computed in float32 (safe under mixed precision).
    """
    pred = torch.sigmoid(logits.float()).clamp(EPS, 1 - EPS)
    target = target.float()
    pos = target.eq(1).float()
    neg = 1.0 - pos
    pos_loss = (torch.log(pred) * (1 - pred) ** alpha * pos).sum()
    neg_loss = (torch.log(1 - pred) * pred**alpha * (1 - target) ** beta * neg).sum()
    num_pos = pos.sum()
    if num_pos == 0:
        return -neg_loss
    return -(pos_loss + neg_loss) / num_pos
