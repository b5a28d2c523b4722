"""Optimiser and learning-rate schedule of the authors' recipe."""

from __future__ import annotations

from typing import Any

import torch


def build_optimizer(params, name: str = "adamw", lr: float = 3e-4, weight_decay: float = 0.01, **options: Any):
    """AdamW (the paper) or Adam / SGD, by name."""
    from dotloc.errors import ConfigError

    name = name.lower()
    if name == "adamw":
        return torch.optim.AdamW(params, lr=lr, weight_decay=weight_decay, **options)
    if name == "adam":
        return torch.optim.Adam(params, lr=lr, weight_decay=weight_decay, **options)
    if name == "sgd":
        return torch.optim.SGD(params, lr=lr, weight_decay=weight_decay, **options)
    raise ConfigError(f"Unknown optimizer {name!r}; choose adamw, adam or sgd.")


def cosine_per_epoch(optimizer: torch.optim.Optimizer, steps_per_epoch: int, eta_min: float = 0.0):
    """CosineAnnealingLR stepped every optimiser step with ``T_max = steps_per_epoch // 2``.

    The learning rate falls from its initial value to ``eta_min`` over half an epoch and rises
    back over the other half: one cosine period per epoch, as in the authors' code.
    """
    t_max = max(1, steps_per_epoch // 2)
    return torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=t_max, eta_min=eta_min)
