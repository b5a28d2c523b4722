"""Gaussian target masks: one small peak of height 1 per head point, merged by maximum.

The paper's targets put a 3x3 Gaussian (sigma 0.5 cells) on cell ``int(x * mask_w / image_w)``.
Beyond the paper, ``subpixel=True`` centres each Gaussian on the point's exact position (the
peak cell stays 1, its neighbours carry the sub-cell position, which a quadratic or soft-argmax
refinement reads back), and :func:`point_sigmas` gives per-point sizes that follow the head size
expected at the frame's altitude, or the local crowd density.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch

from dotloc.errors import ConfigError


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


def subpixel_cells(
    points: torch.Tensor, image_size: tuple[int, int], mask_size: tuple[int, int]
) -> tuple[torch.Tensor, torch.Tensor]:
    """Nearest mask cell (col, row) of each point and its sub-cell offset in cells.

    Pixel centres sit at integer coordinates, so pixel x spans [x - 0.5, x + 0.5) and, in mask
    units, the point lies at ``(x + 0.5) * mask_w / image_w``; cell j spans [j, j + 1) with its
    centre at j + 0.5. Returns the (N, 2) long cells and the (N, 2) offsets from their centres,
    in [-0.5, 0.5) (clipped at the border).
    """
    image_w, image_h = image_size
    mask_w, mask_h = mask_size
    scale = points.new_tensor([mask_w / image_w, mask_h / image_h], dtype=torch.float32)
    pos = (points[:, :2].float() + 0.5) * scale
    cells = pos.floor().long()
    cells[:, 0].clamp_(0, mask_w - 1)
    cells[:, 1].clamp_(0, mask_h - 1)
    return cells, pos - 0.5 - cells.float()


def point_sigmas(
    points: Sequence[torch.Tensor],
    mode: str = "fixed",
    sigma: float = 0.5,
    factor: float = 4.0,
    altitudes: Sequence[torch.Tensor | float] | None = None,
    head_px_at_1m: float = 325.5,
    altitude_scale: float = 0.37,
    knn: int = 3,
    density_beta: float = 0.3,
    min_sigma: float = 0.3,
    max_sigma: float = 2.0,
) -> list[torch.Tensor]:
    """Per-point Gaussian sigmas in mask cells, one (N_i,) tensor per image.

    - ``fixed``: ``sigma`` for every point (the paper: 0.5).
    - ``altitude``: ``altitude_scale * head_px_at_1m / altitude / factor`` (the expected head
      diameter at the point's altitude in cells, times a scale); points without an altitude
      (nan) get ``sigma``.
    - ``density``: ``density_beta * mean distance to the knn nearest points / factor``
      (geometry-adaptive kernels); images with fewer than two points get ``sigma``.

    Adaptive sigmas are clipped to [min_sigma, max_sigma].
    """
    out = []
    for b, p in enumerate(points):
        n = p.shape[0]
        base = torch.full((n,), float(sigma), device=p.device)
        if mode == "fixed" or n == 0:
            out.append(base)
            continue
        if mode == "altitude":
            if altitudes is None:
                raise ConfigError("targets.sigma_mode=altitude needs per-image or per-point altitudes.")
            alt = torch.as_tensor(altitudes[b], dtype=torch.float32, device=p.device).reshape(-1)
            alt = alt.expand(n) if alt.numel() == 1 else alt
            adaptive = altitude_scale * head_px_at_1m / alt.clamp_min(1e-3) / factor
            value = torch.where(torch.isfinite(alt) & (alt > 0), adaptive.clamp(min_sigma, max_sigma), base)
        elif mode == "density":
            if n < 2:
                out.append(base)
                continue
            d = torch.cdist(p[:, :2].float(), p[:, :2].float())
            k = min(knn, n - 1)
            nearest = d.topk(k + 1, largest=False).values[:, 1:]
            value = (density_beta * nearest.mean(dim=1) / factor).clamp(min_sigma, max_sigma)
        else:
            raise ConfigError(f"Unknown targets.sigma_mode {mode!r}; choose fixed, altitude or density.")
        out.append(value)
    return out


def gaussian_targets(
    points: Sequence[torch.Tensor] | torch.Tensor,
    image_size: tuple[int, int],
    mask_size: tuple[int, int],
    sigma: float | Sequence[torch.Tensor] = 0.5,
    radius: int = 1,
    device: torch.device | str | None = None,
    subpixel: bool = False,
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
        subpixel: centre each Gaussian on the point's exact position (nearest cell set to 1)
            instead of on its cell.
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
    offsets = torch.arange(-radius, radius + 1, device=device)
    dy, dx = torch.meshgrid(offsets, offsets, indexing="ij")
    dx, dy = dx.reshape(1, -1), dy.reshape(1, -1)  # (1, K)
    if subpixel:
        cells, sub = subpixel_cells(all_points, image_size, mask_size)
        ex, ey = dx.float() - sub[:, :1], dy.float() - sub[:, 1:]
        values = torch.exp(-(ex**2 + ey**2) / (2 * sigmas[:, None] ** 2))
        values = torch.where((dx == 0) & (dy == 0), torch.ones_like(values), values)
    else:
        cells = point_cells(all_points, image_size, mask_size)
        values = torch.exp(-(dx**2 + dy**2).float() / (2 * sigmas[:, None] ** 2)).expand(cells.shape[0], -1)
    cols = cells[:, :1] + dx  # (N, K)
    rows = cells[:, 1:] + dy
    inside = (cols >= 0) & (cols < mask_w) & (rows >= 0) & (rows < mask_h)
    flat = (image_index[:, None] * mask_h + rows) * mask_w + cols
    out.scatter_reduce_(0, flat[inside], values[inside], reduce="amax")
    return out.view(batch, 1, mask_h, mask_w)
