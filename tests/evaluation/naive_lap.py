"""A literal, loop-by-loop L-AP evaluator written from the protocol text: the test oracle.

Slow (Python loops over detections x GT points) and only used on small random cases to check
that the vectorised evaluator gives exactly the same numbers in both modes.
"""

from __future__ import annotations

import math

import numpy as np

from dotloc.evaluation.frames import sort_key


def _voc_ap(recall: list[float], precision: list[float]) -> float:
    mrec = [0.0, *recall, 1.0]
    mpre = [0.0, *precision, 0.0]
    for i in range(len(mpre) - 2, 0, -1):
        mpre[i] = max(mpre[i], mpre[i + 1])
    total = 0.0
    for i in range(1, len(mrec)):
        if mrec[i] != mrec[i - 1]:
            total += (mrec[i] - mrec[i - 1]) * mpre[i]
    return total


def naive_lap(frames, thresholds, mode="toolkit") -> dict:
    """AP (percent) per threshold by the protocol, one detection and one GT point at a time."""
    toolkit = mode == "toolkit"
    by_seq: dict = {}
    for f in frames:
        by_seq.setdefault(sort_key(f.sequence), []).append(f)
    chosen = []
    for key in sorted(by_seq):
        fs = sorted(by_seq[key], key=lambda f: sort_key(f.frame))
        if not toolkit:
            chosen += fs
            continue
        with_gt = [f for f in fs if len(f.gt) > 0]
        if not with_gt:
            continue
        lo, hi = sort_key(with_gt[0].frame), sort_key(with_gt[-1].frame)
        if any(len(f.pred) > 0 and lo <= sort_key(f.frame) <= hi for f in fs):
            chosen += with_gt
    n_gt = sum(len(f.gt) for f in chosen)
    out = {}
    for tau in thresholds:
        pooled = []  # (confidence, is_tp) in pooled order
        for f in chosen:
            rows = [list(r) for r in f.pred.tolist()]
            if toolkit:
                rows = [
                    [max(0.0, x - 10) + 10, max(0.0, y - 10) + 10, max(0.0, c)] for x, y, c in rows
                ]
                order = sorted(range(len(rows)), key=lambda k: rows[k][2])[::-1]
            else:
                order = sorted(range(len(rows)), key=lambda k: -rows[k][2])
            taken = [False] * len(f.gt)
            for k in order:
                x, y, c = rows[k]
                best, best_d = None, tau
                for g, (gx, gy) in enumerate(f.gt.tolist()):
                    if taken[g]:
                        continue
                    d = math.sqrt((x - gx) ** 2 + (y - gy) ** 2)
                    if toolkit:
                        if d <= best_d:
                            best, best_d = g, d
                    elif d <= tau and (best is None or d < best_d):
                        best, best_d = g, d
                if best is not None:
                    taken[best] = True
                pooled.append((c, best is not None))
        ranked = sorted(range(len(pooled)), key=lambda k: -pooled[k][0])
        tp = fp = 0
        prec, rec = [], []
        for pos, k in enumerate(ranked):
            tp += pooled[k][1]
            fp += not pooled[k][1]
            last_of_tie = pos + 1 == len(ranked) or pooled[ranked[pos + 1]][0] != pooled[k][0]
            if toolkit or last_of_tie:
                prec.append(tp / max(1, tp + fp))
                rec.append(tp / max(1, n_gt))
        out[tau] = _voc_ap(rec, prec) * 100
    return out


def random_points(rng: np.random.Generator, n: int, size: int = 60) -> np.ndarray:
    """Integer-valued points (to provoke equal distances) in a size x size square."""
    return rng.integers(0, size, (n, 2)).astype(np.float64)
