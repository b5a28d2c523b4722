"""Coordinate Attention (Hou, Zhou and Feng, CVPR 2021), as used in the Pixel Distill block."""

from __future__ import annotations

import torch
from torch import nn


class CoordinateAttention(nn.Module):
    """Direction-aware channel attention: ``x * a_h * a_w``.

    The input is average-pooled over width, giving (C, H, 1), and over height, giving (C, 1, W),
    which is transposed to (C, W, 1). Both are concatenated along the spatial axis, squeezed to
    ``m = max(min_mid, C // reduction)`` channels by a 1x1 conv, BatchNorm and h-swish, split
    again, and expanded back to C channels by one 1x1 conv per direction with a sigmoid.

    Parameter names (``conv1``, ``bn1``, ``conv_h``, ``conv_w``) follow the authors' code so
    that their checkpoints load unchanged.
    """

    def __init__(self, channels: int, reduction: int = 32, min_mid: int = 8) -> None:
        super().__init__()
        mid = max(min_mid, channels // reduction)
        self.conv1 = nn.Conv2d(channels, mid, kernel_size=1)
        self.bn1 = nn.BatchNorm2d(mid)
        self.act = nn.Hardswish()
        self.conv_h = nn.Conv2d(mid, channels, kernel_size=1)
        self.conv_w = nn.Conv2d(mid, channels, kernel_size=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        _, _, h, w = x.shape
        pooled_h = x.mean(dim=3, keepdim=True)  # (B, C, H, 1)
        pooled_w = x.mean(dim=2, keepdim=True).transpose(2, 3)  # (B, C, W, 1)
        y = self.act(self.bn1(self.conv1(torch.cat([pooled_h, pooled_w], dim=2))))
        y_h, y_w = torch.split(y, [h, w], dim=2)
        a_h = torch.sigmoid(self.conv_h(y_h))  # (B, C, H, 1)
        a_w = torch.sigmoid(self.conv_w(y_w.transpose(2, 3)))  # (B, C, 1, W)
        return x * a_h * a_w
