"""Stems that bring the full-resolution image down to the encoder's input size.

- ``pd``: Pixel Distill (learned, uses every pixel).
- ``interpolate``: bilinear resize by 1/f (``align_corners=True``), the paper's "Dot" baseline.
- ``none``: the encoder sees the full image.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from dotloc.errors import ConfigError
from dotloc.models.pixel_distill import PixelDistill
from dotloc.models.reduction import STEMS, check_factor, check_stem

__all__ = ["STEMS", "InterpolateStem", "build_stem"]


class InterpolateStem(nn.Module):
    """Bilinear downscaling by an integer factor, without parameters."""

    def __init__(self, factor: int) -> None:
        super().__init__()
        self.factor = check_factor(factor, "interpolate")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h, w = x.shape[-2:]
        size = (h // self.factor, w // self.factor)
        return F.interpolate(x, size=size, mode="bilinear", align_corners=True)


def build_stem(name: str, factor: int, in_channels: int = 3, **options) -> nn.Module:
    """Build the stem called ``name`` (one of :data:`STEMS`) for reduction factor ``factor``.

    ``options`` go to :class:`~dotloc.models.pixel_distill.PixelDistill` (for example
    ``coordinate_attention=False``); the other stems take none.
    """
    check_stem(name)
    if name == "pd":
        return PixelDistill(factor=factor, in_channels=in_channels, **options)
    if options:
        raise ConfigError(f"stem={name!r} takes no options; got {sorted(options)}.")
    if name == "interpolate":
        return InterpolateStem(factor)
    check_factor(factor, "none")
    return nn.Identity()
