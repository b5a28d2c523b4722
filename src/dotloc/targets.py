"""Gaussian target masks: one small peak of height 1 per head point, merged by maximum."""

from __future__ import annotations

from collections.abc import Sequence

import torch


def point_cells(
    points: torch.Tensor, image_size: tuple[int, int], mask_size: tuple[int, int]
) -> torch.Tensor:
    """Mask cells (col, row) of image points (x, y): ``int(x * mask_w / image_w)``, clipped.

    Sizes are (width, height). Returns an (N, 2) long tensor.
    """
    image_w, image_h = image_size
    mask_w, mask_h = mask_size
    scale = points.new_tensor([mask_w / image_w, mask_h / image_h])
    cells = (points[:, :2].float() * scale).floor().long()
    cells[:, 0].clamp_(0, mask_w - 1)
    cells[:, 1].clamp_(0, mask_h - 1)
    return cells


def gaussian_targets(
    points: Sequence[torch.Tensor] | torch.Tensor,
    image_size: tuple[int, int],
    mask_size: tuple[int, int],
    sigma: float | Sequence[torch.Tensor] = 0.5,
    radius: int = 1,
    device: torch.device | str | None = None,
) -> torch.Tensor:
    """Target masks (B, 1, mask_h, mask_w) for a batch of point sets, without a loop over points.

    Each point (x, y) in image pixels marks cell ``(int(x * mask_w / image_w), int(y * mask_h /
    image_h))``; a (2r+1)x(2r+1) Gaussian with peak 1 and the given ``sigma`` is drawn around it
    (the authors: r = 1, sigma = 0.5), overlapping Gaussians combined by element-wise maximum.

    Args:
        points: one (N_i, 2) tensor per image (or a single (N, 2) tensor for one image).
        image_size, mask_size: (width, height).
        sigma: one value for all points, or one (N_i,) tensor per image (altitude-adaptive).
        radius: half-size r of the drawn kernel, in cells.
    """
    if isinstance(points, torch.Tensor):
        points = [points]
    mask_w, mask_h = mask_size
    if device is None:
        device = points[0].device if len(points) else "cpu"
    batch = len(points)
    out = torch.zeros(batch * mask_h * mask_w, device=device)
    counts = [int(p.shape[0]) for p in points]
    if sum(counts) == 0:
        return out.view(batch, 1, mask_h, mask_w)
    all_points = torch.cat([p[:, :2].to(device=device, dtype=torch.float32) for p in points])
    image_index = torch.repeat_interleave(
        torch.arange(batch, device=device), torch.tensor(counts, device=device)
    )
    if isinstance(sigma, (int, float)):
        sigmas = torch.full((all_points.shape[0],), float(sigma), device=device)
    else:
        sigmas = torch.cat([torch.as_tensor(s, dtype=torch.float32).reshape(-1).to(device) for s in sigma])
    cells = point_cells(all_points, image_size, mask_size)
    offsets = torch.arange(-radius, radius + 1, device=device)
    dy, dx = torch.meshgrid(offsets, offsets, indexing="ij")
    dx, dy = dx.reshape(1, -1), dy.reshape(1, -1)  # (1, K)
    cols = cells[:, :1] + dx  # (N, K)
    rows = cells[:, 1:] + dy
    values = torch.exp(-(dx**2 + dy**2).float() / (2 * sigmas[:, None] ** 2))
    inside = (cols >= 0) & (cols < mask_w) & (rows >= 0) & (rows < mask_h)
    flat = (image_index[:, None] * mask_h + rows) * mask_w + cols
    out.scatter_reduce_(0, flat[inside], values[inside], reduce="amax")
    return out.view(batch, 1, mask_h, mask_w)
