"""Greedy one-to-one matching of two point sets, vectorised.

Used by the PDL loss (pairs scored by ``sigmoid(2.5 - distance)``) and by F1 at a radius
(pairs scored by closeness). Greedy matching accepts pairs in descending score while both ends
are free; :func:`greedy_match` computes exactly that by rounds of mutually best pairs, which
needs no Python loop over pairs.
"""

from __future__ import annotations

import torch


def radius_pairs(
    a: torch.Tensor, b: torch.Tensor, radius: float, chunk: int = 4096
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """All pairs (i, j) with ``||a_i - b_j|| <= radius``, and their distances.

    ``a`` (N, >=2) and ``b`` (M, >=2) hold x, y in their first two columns. Distances are
    computed in chunks of ``chunk`` rows of ``a`` to bound memory.
    """
    device = a.device
    if a.shape[0] == 0 or b.shape[0] == 0:
        empty = torch.zeros(0, dtype=torch.long, device=device)
        return empty, empty.clone(), torch.zeros(0, device=device)
    pa, pb = a[:, :2].float(), b[:, :2].float()
    out_i, out_j, out_d = [], [], []
    for start in range(0, pa.shape[0], chunk):
        d = torch.cdist(pa[start : start + chunk], pb)
        i, j = (d <= radius).nonzero(as_tuple=True)
        out_i.append(i + start)
        out_j.append(j)
        out_d.append(d[i, j])
    return torch.cat(out_i), torch.cat(out_j), torch.cat(out_d)


def greedy_match(
    i: torch.Tensor, j: torch.Tensor, score: torch.Tensor, n_a: int, n_b: int
) -> tuple[torch.Tensor, torch.Tensor]:
    """Greedy one-to-one matching of candidate pairs by descending ``score``.

    Ties go to the pair listed first. Returns ``(match_a, match_b)``: for each element of
    either set the index of its partner, or -1.
    """
    device = score.device
    match_a = torch.full((n_a,), -1, dtype=torch.long, device=device)
    match_b = torch.full((n_b,), -1, dtype=torch.long, device=device)
    n_pairs = score.numel()
    if n_pairs == 0:
        return match_a, match_b
    order = torch.sort(-score.float(), stable=True).indices
    rank = torch.empty_like(order)
    rank[order] = torch.arange(n_pairs, device=device)
    active = torch.ones(n_pairs, dtype=torch.bool, device=device)
    sentinel = torch.tensor(n_pairs, device=device)
    while bool(active.any()):
        r = torch.where(active, rank, sentinel)
        best_a = torch.full((n_a,), n_pairs, dtype=torch.long, device=device).scatter_reduce(
            0, i, r, reduce="amin"
        )
        best_b = torch.full((n_b,), n_pairs, dtype=torch.long, device=device).scatter_reduce(
            0, j, r, reduce="amin"
        )
        accept = active & (rank == best_a[i]) & (rank == best_b[j])
        match_a[i[accept]] = j[accept]
        match_b[j[accept]] = i[accept]
        active &= (match_a[i] < 0) & (match_b[j] < 0)
    return match_a, match_b


def match_within_radius(
    pred: torch.Tensor, gt: torch.Tensor, radius: float
) -> tuple[torch.Tensor, torch.Tensor]:
    """Greedy one-to-one matching of predictions to ground truth by distance within ``radius``.

    Closest pairs are taken first. Returns ``(match_pred, match_gt)`` as :func:`greedy_match`.
    """
    i, j, d = radius_pairs(pred, gt, radius)
    return greedy_match(i, j, -d, pred.shape[0], gt.shape[0])
