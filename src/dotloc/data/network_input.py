"""From a frame to the network's input: pad or resize to its size, then normalise.

``pad`` (the paper, the default) puts the frame at the top-left of a black canvas of the network
input size (3840 x 2160 -> 3840 x 2176), so points keep their coordinates. ``resize`` (the
authors' code) stretches the frame to the input size and scales the points like albumentations
does (x * W_in / w). Either way the returned scale maps network-input pixels back to the frame.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np
import torch

from dotloc.errors import ConfigError, DataError

PAD_MODES = ("pad", "resize")


def fit_to_network(
    image: np.ndarray,
    points: np.ndarray,
    size: tuple[int, int],
    mode: str = "pad",
    name: str = "image",
) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    """Bring an H x W x 3 image and its points to the network input ``size`` = (w, h).

    Returns:
        The image, the points in network-input pixels, and (sx, sy): frame pixels per
        network-input pixel.

    Raises:
        DataError: ``pad`` with a frame larger than the input, naming ``name`` and both sizes.
    """
    height, width = image.shape[:2]
    net_w, net_h = size
    if (width, height) == (net_w, net_h):
        return image, points, (1.0, 1.0)
    if mode == "resize":
        resized = cv2.resize(image, (net_w, net_h), interpolation=cv2.INTER_LINEAR)
        factor = np.array([net_w / width, net_h / height], dtype=np.float32)
        return resized, points * factor, (width / net_w, height / net_h)
    if mode != "pad":
        raise ConfigError(f"data.pad_mode: got {mode!r}; choose one of {PAD_MODES}")
    if width > net_w or height > net_h:
        raise DataError(
            f"{name}: {width}x{height} is larger than the network input {net_w}x{net_h} and "
            "cannot be padded to it; set data.pad_mode=resize, or data.image_size to at least "
            "the frame size"
        )
    padded = cv2.copyMakeBorder(
        image, 0, net_h - height, 0, net_w - width, cv2.BORDER_CONSTANT, value=(0, 0, 0)
    )
    return padded, points, (1.0, 1.0)


class Normalizer:
    """uint8 H x W x 3 RGB -> float32 3 x H x W tensor ``(x / 255 - mean) / std``.

    Uses OpenCV's SIMD loops per channel: about 4x faster than a torch permute-and-divide at 4K.
    """

    def __init__(self, mean: Sequence[float], std: Sequence[float]) -> None:
        self.mean = tuple(float(v) for v in mean)
        self.std = tuple(float(v) for v in std)
        if len(self.mean) != 3 or len(self.std) != 3 or min(self.std) <= 0:
            raise ConfigError(
                f"data.mean / data.std: need three values each, std > 0; got {mean!r}, {std!r}"
            )
        self._scale = [1.0 / (255.0 * s) for s in self.std]
        self._offset = [-m / s for m, s in zip(self.mean, self.std)]

    def __call__(self, image: np.ndarray) -> torch.Tensor:
        height, width = image.shape[:2]
        out = np.empty((3, height, width), dtype=np.float32)
        for channel, plane in enumerate(cv2.split(image)):
            out[channel] = plane
            cv2.multiply(out[channel], self._scale[channel], dst=out[channel])
            cv2.add(out[channel], self._offset[channel], dst=out[channel])
        return torch.from_numpy(out)


def to_chw_uint8(image: np.ndarray) -> torch.Tensor:
    """uint8 H x W x 3 -> uint8 3 x H x W tensor (normalised later, on the device).

    A view of the pixels in channels-last order, not a copy: the loader worker stacks the batch
    in that order (one copy, :func:`~dotloc.data.collate.stack_images`) and the device makes
    it contiguous (:func:`normalize_batch`), so the worker never transposes a 4K frame.
    """
    return torch.from_numpy(np.ascontiguousarray(image)).permute(2, 0, 1)


def normalize_batch(
    images: torch.Tensor, mean: Sequence[float], std: Sequence[float]
) -> torch.Tensor:
    """uint8 (B, 3, H, W) on any device, in any memory order -> contiguous float32
    ``(x / 255 - mean) / std``."""
    images = images.contiguous()
    mean_t = torch.tensor(mean, device=images.device, dtype=torch.float32).view(1, 3, 1, 1)
    std_t = torch.tensor(std, device=images.device, dtype=torch.float32).view(1, 3, 1, 1)
    return (images.float() / 255.0 - mean_t) / std_t
