"""Training losses: PDL (the paper's) and the MSE baseline, both with deep supervision."""

from __future__ import annotations

from typing import Any

from torch import nn

from dotloc.errors import ConfigError
from dotloc.losses.focal import penalty_reduced_focal_loss
from dotloc.losses.mse import MSELoss
from dotloc.losses.pdl import PDLLoss, warmup_threshold

LOSSES = {"pdl": PDLLoss, "mse": MSELoss}
#: How each loss's heads are read out at inference (see dotloc.point_extraction.activate).
READOUT = {"pdl": "sigmoid", "mse": "mse"}


def build_loss(name: str, factor: int, **options: Any) -> nn.Module:
    """The loss called ``name`` (``pdl`` or ``mse``) for a network with reduction ``factor``."""
    if name not in LOSSES:
        raise ConfigError(f"Unknown loss {name!r}; choose one of {', '.join(LOSSES)}.")
    if name == "pdl":
        return PDLLoss(factor=factor, **options)
    return MSELoss(**options)


__all__ = ["LOSSES", "READOUT", "MSELoss", "PDLLoss", "build_loss", "penalty_reduced_focal_loss", "warmup_threshold"]
