"""``predict_points``: frames in, (x, y, confidence) points in original pixels out.

Two strategies, the rows of the paper's Table 3:

- ``full``: the whole frame goes through the model; its stem (``pd`` = "Dot + PD",
  ``interpolate`` = "Dot") brings it down by f inside the network, which pads it to a multiple
  of ``32 * f`` at the bottom and right.
- ``sliding_window``: the frame is cut into N x M tiles (:mod:`dotloc.inference.sliding_window`),
  each tile goes through the model like a frame, and the tiles' points are merged so that a
  point on a seam or in an overlap counts once ("Dot + SW").

With ``input_size=(w, h)`` every model input (the frame, or each tile) is first resized
bilinearly to w x h, as the authors' code resizes 2160 to 2176, and the points are scaled back.

The model is a :class:`~dotloc.models.DotNet` or anything with the same small surface:
``factor``, ``readout``, ``normalize(batch)`` and ``__call__(batch) -> logits`` (a tensor, or
a list whose first entry is the main head), such as
:class:`~dotloc.inference.onnx_runtime.OnnxDotModel`.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence
from typing import Any, Literal

import numpy as np
import torch
import torch.nn.functional as F

from dotloc.errors import ConfigError, DataError
from dotloc.inference import memory
from dotloc.inference.sliding_window import Tile, tile_grid, whole_frame
from dotloc.neighbour_support import DEFAULT_SUPPORT_RADIUS, apply_support, check_support
from dotloc.option_types import size_pair, tile_counts
from dotloc.point_extraction import extract_points

STRATEGIES = ("full", "sliding_window", "auto")
Strategy = Literal["full", "sliding_window", "auto"]


def model_device(model: Any) -> torch.device:
    """The device a model's parameters (or its ``device`` attribute) live on; CPU otherwise."""
    if isinstance(model, torch.nn.Module):
        for tensor in model.parameters():
            return tensor.device
        for tensor in model.buffers():
            return tensor.device
    return torch.device(getattr(model, "device", "cpu"))


def main_logits(output: Any) -> torch.Tensor:
    """The main head's logits from a model output (a tensor, or a list of heads finest first)."""
    if isinstance(output, (list, tuple)):
        output = output[0]
    if isinstance(output, np.ndarray):
        output = torch.from_numpy(output)
    if not isinstance(output, torch.Tensor) or output.dim() != 4:
        raise ConfigError(
            f"The model returned {type(output).__name__} {getattr(output, 'shape', '')}; "
            f"predict_points needs (B, 1, h, w) logits or a list of them."
        )
    return output


def _frames(images: Any, model: Any, device: torch.device) -> Iterator[torch.Tensor]:
    """Normalised (1, 3, H, W) float tensors on ``device``, one per frame."""
    if isinstance(images, torch.Tensor):
        if images.dim() != 4 or images.shape[1] != 3:
            raise DataError(
                f"A tensor of images must be (B, 3, H, W); got shape {tuple(images.shape)}. "
                f"Pass a list of H x W x 3 uint8 RGB arrays for raw frames."
            )
        for i in range(images.shape[0]):
            frame = images[i : i + 1].to(device)
            if frame.dtype == torch.uint8:
                frame = model.normalize(frame)
            elif not frame.is_floating_point():
                raise DataError(f"Image tensors must be uint8 or float; got {frame.dtype}.")
            yield frame.float()
        return
    if isinstance(images, np.ndarray):
        images = [images] if images.ndim == 3 else list(images)
    for i, image in enumerate(images):
        if not isinstance(image, np.ndarray) or image.dtype != np.uint8:
            raise DataError(
                f"Image {i} is {type(image).__name__} of {getattr(image, 'dtype', '?')}; pass "
                f"H x W x 3 uint8 RGB arrays, or a (B, 3, H, W) float tensor already normalised."
            )
        if image.ndim != 3 or image.shape[2] != 3:
            raise DataError(
                f"Image {i} has shape {image.shape}; expected H x W x 3 (RGB). Convert grayscale "
                f"or RGBA frames to RGB first."
            )
        # H x W x 3 to a contiguous (1, 3, H, W): the network runs markedly slower on CPU on a
        # channels-last input, and copying the uint8 frame is the cheapest place to fix that
        frame = torch.from_numpy(image).to(device).permute(2, 0, 1).contiguous()[None]
        yield model.normalize(frame).float()


def _check_options(
    strategy: str, input_size: Sequence[int] | None, batch_size: int
) -> tuple[int, int] | None:
    if strategy not in STRATEGIES:
        raise ConfigError(
            f"Unknown inference strategy {strategy!r}; choose one of {', '.join(STRATEGIES)}."
        )
    if not isinstance(batch_size, int) or batch_size < 1:
        raise ConfigError(f"batch_size must be a positive int; got {batch_size!r}.")
    return size_pair(input_size, "input_size")


def _autocast(
    device: torch.device, half: bool | None, model: Any
) -> contextlib.AbstractContextManager:
    if half is None:
        half = device.type == "cuda" and isinstance(model, torch.nn.Module)
    if not half:
        return contextlib.nullcontext()
    if device.type != "cuda" or not isinstance(model, torch.nn.Module):
        raise ConfigError(
            f"half=True (fp16 autocast) needs a PyTorch model on a CUDA device; this one runs on "
            f"{device.type}{'' if isinstance(model, torch.nn.Module) else ' (not a torch model)'}. "
            f"Pass half=False (or leave it None)."
        )
    return torch.autocast("cuda", dtype=torch.float16)


def predict_points(
    model: Any,
    images: Sequence[np.ndarray] | np.ndarray | torch.Tensor,
    strategy: Strategy = "full",
    tiles: int | Sequence[int] = (4, 4),
    overlap: float = 0,
    threshold: float = 0.2,
    *,
    kernel: int = 3,
    readout: str | None = None,
    offset: float | str = 0.0,
    refine: str | None = None,
    input_size: Sequence[int] | None = None,
    batch_size: int = 1,
    half: bool | None = None,
    isolated_threshold: float | None = None,
    support_radius: float = DEFAULT_SUPPORT_RADIUS,
) -> list[np.ndarray]:
    """Locate people in frames: per frame an (N, 3) float32 array of x, y, confidence.

    Args:
        model: a :class:`~dotloc.models.DotNet` (any device) or an ``OnnxDotModel``.
        images: a list of H x W x 3 uint8 RGB arrays (normalised with the model's mean/std),
            a (B, 3, H, W) float tensor already normalised, or a uint8 tensor of that shape.
        strategy: ``"full"`` (the whole frame through the model's stem; a frame whose
            estimated memory does not fit is refused with the sliding-window command, see
            :mod:`dotloc.inference.memory`), ``"sliding_window"``, or ``"auto"`` (full, or tiles
            when the frame would not fit).
        tiles: sliding-window grid as (columns, rows), or one int n for n x n (4 for 4K,
            2 for Full HD in the paper).
        overlap: pixels (>= 1) or fraction of a tile (< 1) shared at least by neighbouring
            tiles; points in the shared strips are kept from one tile only.
        threshold: minimum peak score (0.2 in the paper).
        kernel: max-pool window of the peak test.
        readout: ``sigmoid`` or ``mse``; ``None`` takes ``model.readout``.
        offset, refine: passed to :func:`~dotloc.point_extraction.extract_points`.
        input_size: (w, h) to which each model input is resized; ``None`` feeds it as is.
        batch_size: model inputs (frames or tiles of one size) run together.
        half: fp16 autocast; ``None`` uses it on CUDA.
        isolated_threshold, support_radius: neighbour support
            (:mod:`dotloc.neighbour_support`): a point below ``isolated_threshold`` is kept only
            within ``support_radius`` px of one at or above it, over the whole frame (across
            tiles); ``None`` keeps every point above ``threshold``.

    Returns:
        One (N, 3) float32 array per frame, x and y in the frame's own pixels, sorted by
        descending confidence. Points are clipped into the frame, ``[0, W-1] x [0, H-1]``: the
        cell-centre offset or a sub-cell refinement of a mask cell that reaches past the
        frame's edge (a frame whose size is not a multiple of the factor, a 1 x 1 image) would
        otherwise put a point outside it.
    """
    size = _check_options(strategy, input_size, batch_size)
    check_support(threshold, isolated_threshold, support_radius)
    if strategy == "sliding_window":
        tile_counts(tiles)
    device = model_device(model)
    readout = readout or getattr(model, "readout", "sigmoid")
    factor = getattr(model, "factor", 1)
    cast = _autocast(device, half, model)
    if isinstance(model, torch.nn.Module) and model.training:
        raise ConfigError("The model is in training mode; call model.eval() before predict_points.")

    results: list[list[torch.Tensor]] = []
    pending: list[tuple[int, Tile, torch.Tensor]] = []

    def flush() -> None:
        crops = [crop for _, _, crop in pending]
        one = len(crops) == 1 and crops[0].is_contiguous()
        batch = crops[0] if one else torch.cat(crops)  # a whole frame is not copied again
        if size is not None:
            batch = F.interpolate(
                batch, size=(size[1], size[0]), mode="bilinear", align_corners=False
            )
        with torch.inference_mode(), cast:
            output = model(batch)
            logits = main_logits(output).float()
        offsets = getattr(output, "offsets", None)  # a DotNet with an offset head
        points = extract_points(
            logits,
            factor,
            threshold=threshold,
            kernel=kernel,
            readout=readout,
            offset=offset,
            refine=refine,
            offsets=None if offsets is None else offsets.float(),
        )
        for (index, tile, crop), pts in zip(pending, points):
            pts = pts.detach().float().cpu()
            if size is not None:
                pts[:, 0] *= crop.shape[-1] / size[0]
                pts[:, 1] *= crop.shape[-2] / size[1]
            pts[:, 0] += tile.x0
            pts[:, 1] += tile.y0
            results[index].append(pts[tile.in_core(pts)])
        pending.clear()

    sizes: list[tuple[int, int]] = []
    grids: dict[tuple[int, int], tuple[int, int] | None] = {}
    for index, frame in enumerate(_frames(images, model, device)):
        results.append([])
        height, width = frame.shape[-2:]
        sizes.append((int(width), int(height)))
        if strategy == "sliding_window":
            windows = tile_grid(width, height, tiles, overlap, align=factor)
        else:  # full, unless the frame would not fit the memory (dotloc.inference.memory)
            key = (int(width), int(height))
            if key not in grids:
                grids[key] = memory.check_full_frame(model, *key, device, batch_size)
            if grids[key] is None:
                windows = [whole_frame(width, height)]
            elif strategy == "auto":
                windows = tile_grid(width, height, grids[key], overlap, align=factor)
            else:
                raise memory.refusal(*key, grids[key], model, device, batch_size)
        for tile in windows:
            crop = frame[..., tile.y0 : tile.y1, tile.x0 : tile.x1]
            if pending and (len(pending) == batch_size or pending[-1][2].shape != crop.shape):
                flush()
            pending.append((index, tile, crop))
    if pending:
        flush()
    support = (isolated_threshold, support_radius)
    return [_finish(parts, size, support) for parts, size in zip(results, sizes)]


def _finish(
    parts: list[torch.Tensor], size: tuple[int, int], support: tuple[float | None, float]
) -> np.ndarray:
    """One frame's points, clipped into its ``(width, height)``, those neighbour support
    keeps (``support``: isolated threshold, radius), by descending confidence."""
    points = apply_support(torch.cat(parts) if parts else torch.zeros((0, 3)), *support)
    points[:, 0].clamp_(0, size[0] - 1)
    points[:, 1].clamp_(0, size[1] - 1)
    order = torch.argsort(points[:, 2], descending=True, stable=True)
    return points[order].numpy().astype(np.float32, copy=False)
