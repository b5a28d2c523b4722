"""A localisation term that trains: L1 on sub-cell offsets at ground-truth cells (CenterNet).

The paper's regression term carries no gradient (its coordinates come from argwhere). With an
offset head (``model.offset_head=true``) the network predicts, per cell, where inside the cell
the head is; this term supervises it at every ground-truth point's cell, and point extraction
adds the predicted offset to each peak (``offset="center"``).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
import torch.nn.functional as F

from dotloc.targets import point_cells, subpixel_cells


def offset_targets(
    points: torch.Tensor, image_size: tuple[int, int], mask_size: tuple[int, int], subpixel: bool
) -> tuple[torch.Tensor, torch.Tensor]:
    """Cells (col, row) of the points, as the targets place them, and each point's offset from
    its cell's centre in cells."""
    cells = subpixel_cells(points, image_size, mask_size)[0] if subpixel else point_cells(points, image_size, mask_size)
    scale = points.new_tensor([mask_size[0] / image_size[0], mask_size[1] / image_size[1]], dtype=torch.float32)
    position = (points[:, :2].float() + 0.5) * scale - 0.5
    return cells, position - cells.float()


def offset_l1_loss(
    offsets: torch.Tensor, gt_points: Sequence[torch.Tensor], factor: int, subpixel: bool = False
) -> torch.Tensor:
    """Mean L1 between predicted (B, 2, h, w) offsets and the true ones at GT cells (0 if none)."""
    _, _, mask_h, mask_w = offsets.shape
    image_size, mask_size = (mask_w * factor, mask_h * factor), (mask_w, mask_h)
    preds, targets = [], []
    for b, pts in enumerate(gt_points):
        if pts.shape[0] == 0:
            continue
        cells, true = offset_targets(pts.to(offsets.device), image_size, mask_size, subpixel)
        preds.append(offsets[b, :, cells[:, 1], cells[:, 0]].t())
        targets.append(true)
    if not preds:
        return offsets.sum() * 0.0
    return F.l1_loss(torch.cat(preds).float(), torch.cat(targets))
