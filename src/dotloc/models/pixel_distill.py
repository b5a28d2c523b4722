"""The Pixel Distill (PD) stem: every input pixel reaches the encoder at 1/f resolution.

PixelUnshuffle(2) splits the RGB image into four phase-shifted sub-images; each goes through
its own PD block (a further PixelUnshuffle(f/2) when f > 2, Conv3x3 to 16 channels, BatchNorm,
ReLU, Coordinate Attention); the four results are concatenated and fused down to 3 channels so
that ImageNet-pretrained encoders can be used unchanged.
"""

from __future__ import annotations

import torch
from torch import nn

from dotloc.models.coordinate_attention import CoordinateAttention
from dotloc.models.reduction import check_factor


class PixelDistillBlock(nn.Module):
    """One branch of the PD stem, applied to one phase-shifted RGB sub-image."""

    def __init__(
        self,
        in_channels: int = 3,
        out_channels: int = 16,
        unshuffle: int = 1,
        coordinate_attention: bool = True,
    ) -> None:
        super().__init__()
        self.unshuffle = nn.PixelUnshuffle(unshuffle) if unshuffle > 1 else nn.Identity()
        self.conv = nn.Conv2d(in_channels * unshuffle**2, out_channels, kernel_size=3, padding=1)
        self.bn = nn.BatchNorm2d(out_channels)
        self.relu = nn.ReLU(inplace=True)
        self.attn = CoordinateAttention(out_channels) if coordinate_attention else nn.Identity()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.attn(self.relu(self.bn(self.conv(self.unshuffle(x)))))


class PixelDistill(nn.Module):
    """Pixel Distill stem reducing (B, C, H, W) to (B, out_channels, H/f, W/f).

    Args:
        factor: reduction factor f, a power of two >= 2 (2 for Full HD, 4 for 4K in the paper).
        in_channels: channels of the input image.
        block_channels: channels of each of the four PD blocks (16 in the paper).
        fuse_channels: channels of the fusing Conv3x3 (32 in the paper).
        out_channels: channels handed to the encoder (3, so pretrained encoders fit).
        coordinate_attention: keep (paper) or drop the Coordinate Attention of each block.
    """

    def __init__(
        self,
        factor: int = 4,
        in_channels: int = 3,
        block_channels: int = 16,
        fuse_channels: int = 32,
        out_channels: int = 3,
        coordinate_attention: bool = True,
    ) -> None:
        super().__init__()
        self.factor = check_factor(factor, "pd")
        self.in_channels = in_channels
        self.split = nn.PixelUnshuffle(2)
        self.blocks = nn.ModuleList(
            PixelDistillBlock(in_channels, block_channels, factor // 2, coordinate_attention)
            for _ in range(4)
        )
        self.conv_1 = nn.Conv2d(4 * block_channels, fuse_channels, kernel_size=3, padding=1)
        self.bn_1 = nn.BatchNorm2d(fuse_channels)
        self.relu = nn.ReLU(inplace=True)
        self.conv_2 = nn.Conv2d(fuse_channels, out_channels, kernel_size=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = self.split(x)  # channel c * 4 + phase
        branches = [block(x[:, phase::4]) for phase, block in enumerate(self.blocks)]
        x = self.relu(self.bn_1(self.conv_1(torch.cat(branches, dim=1))))
        return self.conv_2(x)
