"""The Dot localisation network: stem, UNet encoder-decoder, deep-supervision heads."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import torch
import torch.nn.functional as F
from segmentation_models_pytorch.base import SegmentationHead
from segmentation_models_pytorch.decoders.unet.decoder import UnetDecoder
from torch import nn

from dotloc.errors import ConfigError
from dotloc.models.cbam import add_cbam
from dotloc.models.encoders import build_encoder
from dotloc.models.reduction import check_factor, check_stem
from dotloc.models.stems import build_stem

DECODER_CHANNELS = (256, 128, 64, 32, 16)
READOUTS = ("sigmoid", "mse")
# How the input is padded to a multiple of 32 * f: ``zeros`` (zero in normalised space, the
# authors' code and every checkpoint before dotloc 0.2) or ``replicate`` (the frame's last row and
# column repeated: no artificial edge whose position the network could learn).
PAD_MODES = ("zeros", "replicate")


class HeadOutputs(list):
    """The deep-supervision logit masks (a list, finest first) and, when the network has an
    offset head, ``offsets``: (B, 2, h, w) sub-cell offsets (column, row) in cells."""

    offsets: torch.Tensor | None = None


class DotNet(nn.Module):
    """UNet on an SMP/timm encoder behind a resolution-reducing stem, with deep supervision.

    Called on a normalised batch (B, C, H, W) of any size it returns ``n_heads`` logit masks of
    size (ceil(H/f), ceil(W/f)), finest decoder level first; the first is the prediction. The
    input is padded at the bottom and right to a multiple of ``32 * f`` (``pad_mode``: zeros or
    replicate) and the padding is cut from the outputs again, so mask cell (i, j) always covers
    image pixels (i*f, j*f) on.

    Submodule names (``pre``, ``encoder``, ``decoder``, ``segmentation_head``) follow the
    authors' code, so their checkpoints load key for key (see :mod:`dotloc.models.official`).
    """

    def __init__(
        self,
        encoder: str = "mit_b2",
        stem: str = "pd",
        factor: int = 4,
        encoder_weights: str | None = None,
        in_channels: int = 3,
        classes: int = 1,
        decoder_channels: Sequence[int] = DECODER_CHANNELS,
        n_heads: int = 3,
        decoder_attention: str | None = None,
        readout: str = "sigmoid",
        stem_options: dict[str, Any] | None = None,
        offset_head: bool = False,
        pad_mode: str = "zeros",
    ) -> None:
        super().__init__()
        if pad_mode not in PAD_MODES:
            raise ConfigError(
                f"Unknown model.pad_mode {pad_mode!r}; choose one of {', '.join(PAD_MODES)}."
            )
        check_stem(stem)
        check_factor(factor, stem)
        if readout not in READOUTS:
            raise ConfigError(f"Unknown readout {readout!r}; choose one of {', '.join(READOUTS)}.")
        decoder_channels = tuple(int(c) for c in decoder_channels)
        if not 1 <= n_heads <= len(decoder_channels):
            raise ConfigError(f"n_heads must be 1..{len(decoder_channels)}; got {n_heads}.")
        self.config = {
            "encoder": encoder,
            "stem": stem,
            "factor": int(factor),
            "in_channels": in_channels,
            "classes": classes,
            "decoder_channels": list(decoder_channels),
            "n_heads": n_heads,
            "decoder_attention": decoder_attention,
            "readout": readout,
            "stem_options": dict(stem_options or {}),
            "offset_head": bool(offset_head),
            "pad_mode": pad_mode,
        }
        self.factor = int(factor)
        self.readout = readout
        self.pad_mode = pad_mode
        self.pre = build_stem(stem, self.factor, in_channels=in_channels, **(stem_options or {}))
        encoder_in = in_channels if stem != "pd" else self.pre.conv_2.out_channels
        self.encoder = build_encoder(encoder, encoder_weights, in_channels=encoder_in)
        self.decoder = _build_decoder(self.encoder.out_channels, decoder_channels, decoder_attention)
        finest_first = decoder_channels[::-1][:n_heads]
        self.segmentation_head = nn.ModuleList(
            SegmentationHead(c, classes, kernel_size=3) for c in finest_first
        )
        # Beyond the paper: a CenterNet-style head regressing each cell's sub-cell offset.
        self.offset_head = SegmentationHead(decoder_channels[-1], 2, kernel_size=3) if offset_head else None
        self.register_buffer("mean", torch.zeros(in_channels), persistent=False)
        self.register_buffer("std", torch.ones(in_channels), persistent=False)

    @property
    def multiple(self) -> int:
        """Input height and width are padded to a multiple of this."""
        stride = 32
        if self.config["stem"] == "none":
            return max(stride, self.factor)
        return stride * self.factor

    def set_normalization(self, mean: Sequence[float], std: Sequence[float]) -> None:
        """Store the dataset's per-channel mean and std (inputs in 0..1) for :meth:`normalize`."""
        self.mean.copy_(torch.as_tensor(mean, dtype=self.mean.dtype))
        self.std.copy_(torch.as_tensor(std, dtype=self.std.dtype))

    def normalize(self, images: torch.Tensor) -> torch.Tensor:
        """Turn (B, C, H, W) images in 0..255 (uint8) or 0..1 (float) into network input."""
        x = images.float() if images.dtype == torch.uint8 else images.float().clone()
        if images.dtype == torch.uint8:
            x.div_(255.0)
        return x.sub_(self.mean.view(1, -1, 1, 1)).div_(self.std.view(1, -1, 1, 1))

    def mask_size(self, height: int, width: int) -> tuple[int, int]:
        """(h, w) of the output masks for an input of ``height`` x ``width``."""
        return math.ceil(height / self.factor), math.ceil(width / self.factor)

    def decoder_levels(self, features: list[torch.Tensor]) -> list[torch.Tensor]:
        """Run the UNet decoder, returning the output of every block, coarsest first."""
        decoder = self.decoder
        shapes = [f.shape[2:] for f in features][::-1]
        features = features[1:][::-1]
        skips = features[1:]
        x = decoder.center(features[0])
        levels = []
        for i, block in enumerate(decoder.blocks):
            h, w = shapes[i + 1]
            x = block(x, h, w, skip_connection=skips[i] if i < len(skips) else None)
            levels.append(x)
        return levels

    def forward(self, x: torch.Tensor) -> HeadOutputs:
        h, w = x.shape[-2:]
        m = self.multiple
        pad_h, pad_w = (-h) % m, (-w) % m
        if pad_h or pad_w:
            mode = "constant" if self.pad_mode == "zeros" else "replicate"
            x = F.pad(x, (0, pad_w, 0, pad_h), mode=mode)
        mask_hw = ((h + pad_h) // self.factor, (w + pad_w) // self.factor)
        levels = self.decoder_levels(self.encoder(self.pre(x)))
        out_h, out_w = self.mask_size(h, w)

        def to_mask(y: torch.Tensor) -> torch.Tensor:
            if y.shape[-2:] != mask_hw:
                y = F.interpolate(y, size=mask_hw, mode="bilinear", align_corners=True)
            return y[..., :out_h, :out_w] if (out_h, out_w) != mask_hw else y

        outputs = HeadOutputs(to_mask(head(level)) for head, level in zip(self.segmentation_head, levels[::-1]))
        if self.offset_head is not None:
            outputs.offsets = torch.tanh(to_mask(self.offset_head(levels[-1]))) * 0.5
        return outputs


def _build_decoder(
    encoder_channels: Sequence[int], decoder_channels: Sequence[int], attention: str | None
) -> nn.Module:
    if attention == "cbam":
        decoder = UnetDecoder(encoder_channels, decoder_channels, n_blocks=len(decoder_channels))
        return add_cbam(decoder)
    if attention not in (None, "scse"):
        raise ConfigError(
            f"Unknown decoder attention {attention!r}; choose null, 'scse' or 'cbam'."
        )
    decoder = UnetDecoder(
        encoder_channels, decoder_channels, n_blocks=len(decoder_channels), attention_type=attention
    )
    # The last block gets no skip connection, so SMP never applies its first attention: drop
    # it, or its parameters would sit unused (and trip DDP's unused-parameter check).
    decoder.blocks[-1].attention1 = nn.Identity()
    return decoder
