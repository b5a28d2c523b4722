"""Helpers of the inference tests: an exact "peak" model and dot frames."""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn


class PeakModel(nn.Module):
    """A stand-in network whose logits are high exactly in the mask cells holding a bright pixel.

    It max-pools the first input channel by ``factor`` (padding like DotNet: ceil(H/f) cells),
    so a white pixel at (x, y) becomes the point (x // f * f, y // f * f). Being local, it finds
    the same points in a tile as in the whole frame, which makes merges checkable exactly.
    """

    def __init__(self, factor: int = 4) -> None:
        super().__init__()
        self.factor = factor
        self.readout = "sigmoid"
        self.register_buffer("mean", torch.zeros(3))
        self.register_buffer("std", torch.ones(3))
        self.calls: list[tuple[int, ...]] = []

    def normalize(self, images: torch.Tensor) -> torch.Tensor:
        x = images.float() / 255.0 if images.dtype == torch.uint8 else images.float()
        return (x - self.mean.view(1, -1, 1, 1)) / self.std.view(1, -1, 1, 1)

    def forward(self, x: torch.Tensor) -> list[torch.Tensor]:
        self.calls.append(tuple(x.shape))
        pooled = F.max_pool2d(x[:, :1], self.factor, ceil_mode=True)
        return [20.0 * pooled - 10.0]


def dot_image(width: int, height: int, dots: list[tuple[int, int]]) -> np.ndarray:
    """A black RGB uint8 frame with one white pixel at each (x, y)."""
    image = np.zeros((height, width, 3), np.uint8)
    for x, y in dots:
        image[y, x] = 255
    return image


def expected_points(dots: list[tuple[int, int]], factor: int) -> np.ndarray:
    """Where PeakModel puts the dots: cell corner (x // f * f, y // f * f), sorted."""
    pts = np.array([(x // factor * factor, y // factor * factor) for x, y in dots], np.float32)
    return sorted_xy(pts)


def sorted_xy(points: np.ndarray) -> np.ndarray:
    """x, y columns of ``points`` in lexicographic order, for order-free comparison."""
    xy = np.asarray(points)[:, :2]
    return xy[np.lexsort((xy[:, 1], xy[:, 0]))]
