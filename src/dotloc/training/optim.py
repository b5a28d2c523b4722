"""Optimisers and learning-rate schedules by name: one registry each.

``optimizer.name`` picks a class of :data:`OPTIMIZERS` (AdamW, the paper's; Adam, SGD), built as
``cls(params, lr=..., weight_decay=..., **options)``. ``scheduler.name`` picks a builder of
:data:`SCHEDULERS`, ``(optimizer, steps_per_epoch, total_steps, **options)``, stepped every
optimiser step: the authors' per-epoch cosine, or one warm-up + cosine; ``none`` keeps the rate
constant. A new one is a function or class and one line in its registry.
"""

from __future__ import annotations

from typing import Any

import torch

from dotloc.errors import ConfigError

#: Optimiser classes by ``optimizer.name`` (case-insensitive).
OPTIMIZERS: dict[str, type[torch.optim.Optimizer]] = {
    "adamw": torch.optim.AdamW,
    "adam": torch.optim.Adam,
    "sgd": torch.optim.SGD,
}


def build_optimizer(params, name: str = "adamw", lr: float = 3e-4, weight_decay: float = 0.01, **options: Any):
    """The optimiser registered as ``name`` (AdamW, the paper's, by default) over ``params``."""
    key = str(name).lower()
    if key not in OPTIMIZERS:
        raise ConfigError(f"Unknown optimizer {name!r}; choose one of {', '.join(OPTIMIZERS)} (optimizer.name=adamw).")
    return OPTIMIZERS[key](params, lr=lr, weight_decay=weight_decay, **options)


def cosine_per_epoch(
    optimizer: torch.optim.Optimizer,
    steps_per_epoch: int,
    total_steps: int | None = None,
    eta_min: float = 0.0,
):
    """CosineAnnealingLR stepped every optimiser step with ``T_max = steps_per_epoch // 2``.

    The learning rate falls from its initial value to ``eta_min`` over half an epoch and rises
    back over the other half: one cosine period per epoch, as in the authors' code.
    """
    t_max = max(1, steps_per_epoch // 2)
    return torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=t_max, eta_min=eta_min)


def warmup_cosine(
    optimizer: torch.optim.Optimizer,
    steps_per_epoch: int,
    total_steps: int,
    warmup_epochs: float = 1.0,
    eta_min: float = 0.0,
):
    """Linear warm-up from 1 % of the learning rate over ``warmup_epochs``, then one cosine decay
    to ``eta_min`` at the last step: the rate is lowest when the run ends, not at its peak at
    every epoch end as with :func:`cosine_per_epoch`."""
    if warmup_epochs < 0:
        raise ConfigError(f"scheduler.warmup_epochs must be >= 0, got {warmup_epochs!r}")
    warmup = min(round(warmup_epochs * steps_per_epoch), max(0, total_steps - 1))
    decay = torch.optim.lr_scheduler.CosineAnnealingLR(
        optimizer, T_max=max(1, total_steps - warmup), eta_min=eta_min
    )
    if warmup == 0:
        return decay
    ramp = torch.optim.lr_scheduler.LinearLR(optimizer, start_factor=0.01, total_iters=warmup)
    return torch.optim.lr_scheduler.SequentialLR(optimizer, [ramp, decay], milestones=[warmup])


#: Schedule builders by ``scheduler.name``.
SCHEDULERS = {"cosine_epoch": cosine_per_epoch, "warmup_cosine": warmup_cosine}


def build_scheduler(
    optimizer: torch.optim.Optimizer,
    steps_per_epoch: int,
    total_steps: int,
    name: str | None = "cosine_epoch",
    **options: Any,
):
    """The schedule registered as ``name`` for ``optimizer``, or None for ``none`` / null."""
    if name in (None, "none"):
        return None
    if name not in SCHEDULERS:
        raise ConfigError(
            f"Unknown scheduler {name!r}; choose one of {', '.join(SCHEDULERS)} or none (scheduler.name=...)."
        )
    return SCHEDULERS[name](optimizer, steps_per_epoch, total_steps, **options)
