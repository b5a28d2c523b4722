"""Greedy one-to-one matching equals the sequential definition."""

from __future__ import annotations

import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from dotloc.matching import greedy_match, match_within_radius, radius_pairs


def sequential_greedy(i, j, score, n_a, n_b):
    order = sorted(range(len(score)), key=lambda k: (-float(score[k]), k))
    match_a, match_b = [-1] * n_a, [-1] * n_b
    for k in order:
        a, b = int(i[k]), int(j[k])
        if match_a[a] < 0 and match_b[b] < 0:
            match_a[a], match_b[b] = b, a
    return match_a, match_b


@settings(max_examples=150, deadline=None)
@given(
    st.integers(0, 12),
    st.integers(0, 12),
    st.lists(st.tuples(st.integers(0, 11), st.integers(0, 11), st.integers(0, 5)), max_size=60),
)
def test_greedy_match_equals_sequential_greedy(n_a: int, n_b: int, pairs) -> None:
    pairs = sorted({(a, b): s for a, b, s in pairs if a < n_a and b < n_b}.items())
    i = torch.tensor([p[0][0] for p in pairs], dtype=torch.long)
    j = torch.tensor([p[0][1] for p in pairs], dtype=torch.long)
    score = torch.tensor([float(p[1]) for p in pairs])  # small integers: many ties
    match_a, match_b = greedy_match(i, j, score, n_a, n_b)
    exp_a, exp_b = sequential_greedy(i.tolist(), j.tolist(), score.tolist(), n_a, n_b)
    assert match_a.tolist() == exp_a
    assert match_b.tolist() == exp_b


def test_radius_pairs_in_chunks() -> None:
    a = torch.tensor([[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]])
    b = torch.tensor([[0.0, 3.0], [10.0, 5.0], [30.0, 0.0]])
    i, j, d = radius_pairs(a, b, 5.0, chunk=1)
    assert sorted(zip(i.tolist(), j.tolist())) == [(0, 0), (1, 1)]
    assert sorted(d.tolist()) == [3.0, 5.0]


def test_match_within_radius_takes_closest_first() -> None:
    pred = torch.tensor([[0.0, 0.0], [3.0, 0.0]])
    gt = torch.tensor([[2.0, 0.0]])
    match_pred, match_gt = match_within_radius(pred, gt, 5.0)
    assert match_pred.tolist() == [-1, 0] and match_gt.tolist() == [1]
    empty_pred, empty_gt = match_within_radius(torch.zeros(0, 2), gt, 5.0)
    assert empty_pred.numel() == 0 and empty_gt.tolist() == [-1]
