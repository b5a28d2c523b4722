"""Photometric augmentation of a uint8 batch on its device, as torch tensor ops.

The recipe's pixel-only transforms (see :mod:`dotloc.data.augment`) with albumentations 2.0.8's
parameter distributions and OneOf / p structure, one draw per sample:

1. noise, p ``noise_p``: one of ISO noise (weight ``iso_noise_weight``) and Gaussian noise
   (weight ``gauss_noise_weight``);
2. colour, p ``color_p``: one of colour jitter (weight ``color_jitter_weight``) and RGB shift
   (weight ``rgb_shift_weight``);
3. gamma, p ``gamma_p``.

Each transform follows albumentations' arithmetic on uint8 (values truncated to 0..255 after
every step): gamma ``floor(255 (x / 255) ** (g / 100))`` with g uniform in ``gamma_limit``;
colour jitter's brightness (x b), contrast (around the mean grey level), saturation (blend
with the grey image) and hue (a hue rotation of ``360 h`` degrees) in a random order, with b,
c, s uniform in ``1 +- brightness / contrast / saturation`` (b at least 0) and h in ``+-hue``;
RGB shift one uniform offset in ``+-rgb_shift`` per channel; Gaussian noise N(0, (255 s)^2)
per pixel and channel with s uniform in ``gauss_std``; ISO noise in HLS: Poisson counts of mean
``std(L) * intensity`` raise the lightness by ``count * intensity * (1 - L)`` and a
N(0, ``color_shift * intensity``) degree offset moves the hue.

Differences from the CPU path, which runs these transforms before the resized crop and the
canvas: here they run on the network-input batch, after them. A resized crop (p 0.4 with the
recipe) thus no longer stretches the noise grain with the picture, and the canvas's replicated
border gets noise of its own. The black padding that fits a frame to the network input
(``content_size``) is kept black, as the CPU path leaves it.

Randomness: sample ``index`` of epoch ``e`` draws from ``default_rng([seed, e, index, 3])``
(see :mod:`dotloc.data.seeding`), its noise from a torch generator on the batch's device
seeded from that draw, so a batch is a function of the run's seed, the epoch and the samples
alone.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch
from kornia.color import hls_to_rgb, hsv_to_rgb, rgb_to_hls, rgb_to_hsv

from dotloc.data.augment import AugmentConfig

PHOTOMETRIC_SALT = 3  # SampleRandom salts: 1 mosaic, 2 CPU augmentation, 3 device photometric
_GREY = (0.299, 0.587, 0.114)  # OpenCV's RGB2GRAY weights


@dataclass(frozen=True)
class SampleDraw:
    """The photometric parameters drawn for one sample (None: the transform is not applied)."""

    gauss_std: float | None = None
    iso: tuple[float, float] | None = None  # (color_shift, intensity)
    jitter: tuple[float, float, float, float, tuple[int, ...]] | None = None  # b, c, s, h, order
    rgb_shift: tuple[float, float, float] | None = None
    gamma: float | None = None
    noise_seed: int = 0


def _uniform(rng: np.random.Generator, bounds: Sequence[float]) -> float:
    return float(rng.uniform(float(bounds[0]), float(bounds[1])))


def _one_of(rng: np.random.Generator, weights: Sequence[float]) -> int | None:
    """Index chosen with probability proportional to ``weights``; None if all are 0."""
    total = float(sum(weights))
    if total <= 0:
        return None
    return int(rng.choice(len(weights), p=[w / total for w in weights]))


def draw_sample(config: AugmentConfig, rng: np.random.Generator) -> SampleDraw:
    """Draw one sample's photometric parameters from ``config``'s distributions."""
    gauss_std = iso = jitter = rgb_shift = gamma = None
    if rng.random() < config.noise_p:
        choice = _one_of(rng, (config.iso_noise_weight, config.gauss_noise_weight))
        if choice == 0:
            iso = (_uniform(rng, config.iso_color_shift), _uniform(rng, config.iso_intensity))
        elif choice == 1:
            gauss_std = _uniform(rng, config.gauss_std)
    if rng.random() < config.color_p:
        choice = _one_of(rng, (config.color_jitter_weight, config.rgb_shift_weight))
        if choice == 0:
            jitter = (
                _uniform(rng, (max(0.0, 1 - config.brightness), 1 + config.brightness)),
                _uniform(rng, (max(0.0, 1 - config.contrast), 1 + config.contrast)),
                _uniform(rng, (max(0.0, 1 - config.saturation), 1 + config.saturation)),
                _uniform(rng, (-config.hue, config.hue)),
                tuple(int(i) for i in rng.permutation(4)),
            )
        elif choice == 1:
            limit = config.rgb_shift
            rgb_shift = tuple(_uniform(rng, (-limit, limit)) for _ in range(3))
    if rng.random() < config.gamma_p:
        gamma = _uniform(rng, config.gamma_limit) / 100.0
    return SampleDraw(gauss_std, iso, jitter, rgb_shift, gamma, int(rng.integers(2**62)))


def _to_uint8_levels(x: torch.Tensor) -> torch.Tensor:
    """Clip to 0..255 and truncate, as albumentations' uint8 results are."""
    return x.clamp_(0.0, 255.0).floor_()


def _grey(x: torch.Tensor) -> torch.Tensor:
    """(3, H, W) levels -> (1, H, W) OpenCV grey levels, rounded like cv2's uint8 output."""
    weights = torch.tensor(_GREY, device=x.device, dtype=x.dtype).view(3, 1, 1)
    return (x * weights).sum(0, keepdim=True).round_()


def gaussian_noise(x: torch.Tensor, std: float, generator: torch.Generator) -> torch.Tensor:
    """Add N(0, (255 std)^2) per pixel and channel to (3, H, W) levels."""
    noise = torch.randn(x.shape, generator=generator, device=x.device, dtype=x.dtype)
    return _to_uint8_levels(x + noise * (255.0 * std))


def iso_noise(
    x: torch.Tensor, color_shift: float, intensity: float, generator: torch.Generator
) -> torch.Tensor:
    """albumentations' ISONoise on (3, H, W) levels (see the module's docstring)."""
    hls = rgb_to_hls(x.unsqueeze(0) / 255.0)[0]  # H in radians, L and S in 0..1
    hue, light, sat = hls[0], hls[1], hls[2]
    rate = float(light.std(unbiased=False)) * intensity
    counts = torch.poisson(torch.full_like(light, rate), generator=generator)
    shift = torch.randn(light.shape, generator=generator, device=x.device, dtype=x.dtype)
    hue = torch.remainder(hue + shift * (color_shift * intensity * math.pi / 180.0), 2 * math.pi)
    light = (light + counts * intensity * (1.0 - light)).clamp_(0.0, 1.0)
    rgb = hls_to_rgb(torch.stack([hue, light, sat]).unsqueeze(0))[0]
    return (rgb.clamp_(0.0, 1.0) * 255.0).round_()


def _hue(x: torch.Tensor, factor: float) -> torch.Tensor:
    if factor == 0:
        return x
    hsv = rgb_to_hsv(x.unsqueeze(0) / 255.0)[0]
    hsv[0] = torch.remainder(hsv[0] + factor * 2 * math.pi, 2 * math.pi)
    return _to_uint8_levels(hsv_to_rgb(hsv.unsqueeze(0))[0] * 255.0 + 0.5)


def color_jitter(
    x: torch.Tensor, brightness: float, contrast: float, saturation: float, hue: float,
    order: Sequence[int],
) -> torch.Tensor:
    """Brightness, contrast, saturation and hue of (3, H, W) levels, in ``order``."""
    for step in order:
        if step == 0:
            x = _to_uint8_levels(x * brightness)
        elif step == 1:
            x = _to_uint8_levels(x * contrast + _grey(x).mean() * (1.0 - contrast))
        elif step == 2:
            x = _to_uint8_levels(x * saturation + _grey(x) * (1.0 - saturation) + 0.5)
        else:
            x = _hue(x, hue)
    return x


def rgb_shift(x: torch.Tensor, shifts: Sequence[float]) -> torch.Tensor:
    """Add one offset per channel to (3, H, W) levels."""
    offsets = torch.tensor(shifts, device=x.device, dtype=x.dtype).view(3, 1, 1)
    return _to_uint8_levels(x + offsets)


def gamma_lut(x: torch.Tensor, gamma: float) -> torch.Tensor:
    """albumentations' uint8 gamma table, ``floor(255 (v / 255) ** gamma)``, on (3, H, W) levels."""
    table = (torch.arange(256, device=x.device, dtype=torch.float64) / 255.0) ** gamma * 255.0
    return table.floor().to(x.dtype)[x.long()]


def apply_draw(x: torch.Tensor, draw: SampleDraw) -> torch.Tensor:
    """Apply one sample's draw to its (3, H, W) float levels (0..255); returns new levels."""
    generator = None
    if draw.gauss_std is not None or draw.iso is not None:
        generator = torch.Generator(device=x.device).manual_seed(draw.noise_seed)
    if draw.iso is not None:
        x = iso_noise(x, *draw.iso, generator)
    elif draw.gauss_std is not None:
        x = gaussian_noise(x, draw.gauss_std, generator)
    if draw.jitter is not None:
        x = color_jitter(x, *draw.jitter)
    elif draw.rgb_shift is not None:
        x = rgb_shift(x, draw.rgb_shift)
    if draw.gamma is not None:
        x = gamma_lut(x, draw.gamma)
    return x


class DevicePhotometric:
    """The recipe's photometric augmentation for uint8 (B, 3, H, W) batches on any device.

    Args:
        config: the augmentation's probabilities and ranges.
        seed: the run's seed (the training dataset's :class:`~dotloc.data.seeding.SampleRandom`).
    """

    def __init__(self, config: AugmentConfig, seed: int) -> None:
        self.config = config
        self.seed = int(seed)

    def draws(self, epoch: int, indices: Sequence[int]) -> list[SampleDraw]:
        """The draws of the samples ``indices`` of ``epoch``."""
        return [
            draw_sample(
                self.config, np.random.default_rng([self.seed, epoch, int(i), PHOTOMETRIC_SALT])
            )
            for i in indices
        ]

    def __call__(
        self,
        images: torch.Tensor,
        epoch: int,
        indices: Sequence[int],
        content_sizes: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """Augment ``images`` (uint8, B x 3 x H x W); ``indices`` are the samples' dataset
        indices, ``content_sizes`` (B, 2) the (w, h) of each sample's picture at the top left
        (the rest, black padding, stays black). Returns a new uint8 batch."""
        if images.dtype != torch.uint8 or images.dim() != 4 or images.shape[1] != 3:
            raise ValueError(f"need a uint8 (B, 3, H, W) batch, got {images.dtype} {tuple(images.shape)}")
        out = images.clone()
        for b, draw in enumerate(self.draws(epoch, indices)):
            if all(v is None for v in (draw.gauss_std, draw.iso, draw.jitter, draw.rgb_shift, draw.gamma)):
                continue
            width, height = images.shape[3], images.shape[2]
            if content_sizes is not None:
                width, height = (int(v) for v in content_sizes[b])
            region = images[b, :, :height, :width].float()
            out[b, :, :height, :width] = apply_draw(region, draw).to(torch.uint8)
        return out
