"""Training losses: PDL (the paper's) and the MSE baseline, both with deep supervision; the
registry :data:`LOSSES` builds them by name."""

from __future__ import annotations

from dotloc.losses.focal import penalty_reduced_focal_loss
from dotloc.losses.mse import MSELoss
from dotloc.losses.pdl import PDLLoss, warmup_threshold
from dotloc.losses.registry import (
    LOSSES,
    READOUT,
    build_loss,
    loss_class,
    loss_network_options,
    loss_readout,
)

__all__ = [
    "LOSSES",
    "READOUT",
    "MSELoss",
    "PDLLoss",
    "build_loss",
    "loss_class",
    "loss_network_options",
    "loss_readout",
    "penalty_reduced_focal_loss",
    "warmup_threshold",
]
