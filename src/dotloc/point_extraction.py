"""Point extraction: from a logit mask to (x, y, confidence) points.

sigmoid (or output / 500 for MSE-trained models) -> 3x3 max-pool peaks -> threshold -> mask
cell (row, col) to image pixel (col * f, row * f), as in the authors' code. Optionally the
cell-centre offset ``(f - 1) / 2`` and a sub-cell refinement of each peak from its 3x3
neighbourhood (``quadratic``: a parabola through the log scores, exact for a Gaussian peak; or
``softargmax``) move points off the cell corner.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import torch
import torch.nn.functional as F

from dotloc.errors import ConfigError

MSE_SCALE = 500.0
Readout = Literal["sigmoid", "mse"]
REFINES = (None, "quadratic", "softargmax")


class Peaks(NamedTuple):
    """Peak cells of a batch of masks: image index, row, column and score of each."""

    batch: torch.Tensor
    row: torch.Tensor
    col: torch.Tensor
    score: torch.Tensor


def activate(logits: torch.Tensor, readout: Readout = "sigmoid") -> torch.Tensor:
    """Scores in 0..1 from head outputs: sigmoid, or output / 500 for MSE-trained heads."""
    if readout == "sigmoid":
        return torch.sigmoid(logits.float())
    if readout == "mse":
        return logits.float() / MSE_SCALE
    raise ConfigError(f"Unknown readout {readout!r}; choose 'sigmoid' or 'mse'.")


def _as_bhw(masks: torch.Tensor) -> torch.Tensor:
    if masks.dim() == 4:
        if masks.shape[1] != 1:
            raise ValueError(f"expected one channel, got masks of shape {tuple(masks.shape)}")
        return masks[:, 0]
    if masks.dim() == 3:
        return masks
    if masks.dim() == 2:
        return masks[None]
    raise ValueError(f"expected masks of shape (B, 1, H, W), (B, H, W) or (H, W); got {tuple(masks.shape)}")


def find_peaks(scores: torch.Tensor, threshold: float = 0.2, kernel: int = 3) -> Peaks:
    """Cells that equal the maximum of their ``kernel`` x ``kernel`` neighbourhood and exceed ``threshold``."""
    if kernel < 1 or kernel % 2 == 0:
        raise ConfigError(f"The peak kernel must be an odd size >= 1; got {kernel}.")
    s = _as_bhw(scores)
    pooled = F.max_pool2d(s[:, None], kernel, stride=1, padding=kernel // 2)[:, 0]
    keep = (s == pooled) & (s > threshold)
    b, r, c = keep.nonzero(as_tuple=True)
    return Peaks(b, r, c, s[b, r, c])


def subcell_offsets(scores: torch.Tensor, peaks: Peaks, method: str) -> tuple[torch.Tensor, torch.Tensor]:
    """Sub-cell (d_col, d_row) of each peak, in cells within [-0.5, 0.5], from its 3x3 neighbourhood."""
    s = F.pad(_as_bhw(scores)[:, None], (1, 1, 1, 1), mode="replicate")[:, 0]
    b, r, c = peaks.batch, peaks.row + 1, peaks.col + 1
    offs = torch.arange(-1, 2, device=s.device)
    patch = s[b[:, None, None], r[:, None, None] + offs[None, :, None], c[:, None, None] + offs[None, None, :]]
    if method == "quadratic":
        # a parabola through the log scores: exact for a Gaussian peak
        patch = patch.clamp_min(1e-6).log()

        def fit(minus, centre, plus):
            denom = minus - 2 * centre + plus
            delta = 0.5 * (minus - plus) / torch.where(denom.abs() > 1e-12, denom, torch.ones_like(denom))
            return torch.where(denom < -1e-12, delta, torch.zeros_like(delta)).clamp(-0.5, 0.5)

        d_col = fit(patch[:, 1, 0], patch[:, 1, 1], patch[:, 1, 2])
        d_row = fit(patch[:, 0, 1], patch[:, 1, 1], patch[:, 2, 1])
        return d_col, d_row
    if method == "softargmax":
        w = patch.clamp_min(0)
        total = w.sum(dim=(1, 2)).clamp_min(1e-12)
        d_col = (w.sum(dim=1) * offs).sum(dim=1) / total
        d_row = (w.sum(dim=2) * offs).sum(dim=1) / total
        return d_col.clamp(-0.5, 0.5), d_row.clamp(-0.5, 0.5)
    raise ConfigError(f"Unknown refinement {method!r}; choose one of {REFINES}.")


def extract_points(
    logits: torch.Tensor,
    factor: float | tuple[float, float] = 1.0,
    threshold: float = 0.2,
    kernel: int = 3,
    readout: Readout = "sigmoid",
    offset: float | str = 0.0,
    refine: str | None = None,
    offsets: torch.Tensor | None = None,
) -> list[torch.Tensor]:
    """Points per image, each an (N, 3) tensor of x, y (image pixels) and confidence.

    Args:
        logits: (B, 1, H, W) head outputs (on any device; the points stay there).
        factor: image pixels per mask cell, one value or (fx, fy).
        threshold: minimum score of a peak (0.2 in the paper).
        kernel: max-pool window of the peak test (3 in the paper).
        readout: ``sigmoid`` (PDL-trained) or ``mse`` (MSE-trained: output / 500).
        offset: added to both coordinates after scaling: 0 as in the authors' code, or
            ``"center"`` for the cell centre ``(f - 1) / 2``.
        refine: ``None``, ``"quadratic"`` or ``"softargmax"`` sub-cell refinement.
        offsets: optional (B, 2, H, W) predicted sub-cell offsets (col, row) in cells, added at
            each peak (the offset head of :mod:`dotloc.losses.offset`).
    """
    if refine not in REFINES:
        raise ConfigError(f"Unknown refinement {refine!r}; choose one of {REFINES}.")
    fx, fy = (float(factor), float(factor)) if isinstance(factor, (int, float)) else map(float, factor)
    scores = activate(logits, readout)
    batch = _as_bhw(scores).shape[0]
    peaks = find_peaks(scores, threshold, kernel)
    col, row = peaks.col.float(), peaks.row.float()
    if refine is not None and peaks.batch.numel():
        d_col, d_row = subcell_offsets(scores, peaks, refine)
        col, row = col + d_col, row + d_row
    if offsets is not None and peaks.batch.numel():
        col = col + offsets[peaks.batch, 0, peaks.row, peaks.col].float()
        row = row + offsets[peaks.batch, 1, peaks.row, peaks.col].float()
    if offset == "center":
        ox, oy = (fx - 1) / 2, (fy - 1) / 2
    elif isinstance(offset, (int, float)):
        ox = oy = float(offset)
    else:
        raise ConfigError(f"offset must be a number or 'center'; got {offset!r}.")
    points = torch.stack([col * fx + ox, row * fy + oy, peaks.score.float()], dim=1)
    counts = torch.bincount(peaks.batch, minlength=batch).tolist()
    return list(torch.split(points, counts))
