"""Flight-level counts: how many distinct people a flight held, predicted against the truth.

* Tr-MAE / Tr-nMAE (uav-dot-track, ``eval/track_eval.py``): per sequence ``|#predicted ids -
  #GT ids|`` and that divided by ``#GT ids``; reported as mean +- standard deviation (numpy's,
  ddof 0) over sequences.
* Video-level MAE, RMSE and WRAE (MovingDroneCrowd / DRNet's video individual counting):
  over sequences ``i`` with true count ``N_i``, predicted ``P_i`` and ``T_i`` frames,
  ``MAE = mean |P_i - N_i|``, ``RMSE = sqrt(mean (P_i - N_i)^2)``, and
  ``WRAE = sum_i T_i / sum_j T_j * |P_i - N_i| / N_i * 100`` (per cent).

* MIAE / MOAE (MovingDroneCrowd, ``misc/utils.py`` ``compute_metrics_all_scenes``): for each
  pair of frames ``(t - k, t)`` (``k`` = ``interval``, 1 here: every frame is a matched frame),
  the inflow is the number of people in frame ``t`` who were not in frame ``t - k`` and the
  outflow the number in ``t - k`` who are not in ``t``; MIAE and MOAE are the mean absolute
  errors of the predicted against the true inflow and outflow, pooled over the pairs of all
  sequences (not averaged per sequence first, as their code pools them). A person is "in" a
  frame when its id has a row there: a track that skips a frame leaves and enters again.

With the predicted count taken as the number of track ids, video MAE equals Tr-MAE; they part
when ``predicted`` holds another count (e.g. after merging tracks of one person). A sequence
without GT people has no relative error: it is left out of Tr-nMAE and WRAE (and counted in
``n_sequences_without_gt``).
"""

from __future__ import annotations

import math
from statistics import fmean

import numpy as np

from dotloc.errors import DataError


def flight_count_metrics(
    gt_counts: list[int] | np.ndarray,
    pred_counts: list[int] | np.ndarray,
    n_frames: list[int] | np.ndarray,
) -> dict[str, float]:
    """Tr-MAE (+ std), Tr-nMAE (+ std), video MAE, RMSE and WRAE over sequences."""
    gt = np.asarray(gt_counts, dtype=float)
    pred = np.asarray(pred_counts, dtype=float)
    frames = np.asarray(n_frames, dtype=float)
    if not (gt.shape == pred.shape == frames.shape) or gt.ndim != 1:
        raise DataError("flight counts: one GT count, predicted count and length per sequence.")
    if len(gt) == 0:
        raise DataError("flight counts: no sequence.")
    err = np.abs(pred - gt)
    has_gt = gt > 0
    rel = err[has_gt] / gt[has_gt]
    weights = frames[has_gt] / frames[has_gt].sum() if has_gt.any() else np.zeros(0)
    nan = float("nan")
    # exactly rounded sums (math.fsum): the same on every CPU and in every sequence order
    return {
        "tr_mae": fmean(err.tolist()),
        "tr_mae_std": float(err.std()),
        "tr_nmae": fmean(rel.tolist()) if len(rel) else nan,
        "tr_nmae_std": float(rel.std()) if len(rel) else nan,
        "video_mae": fmean(err.tolist()),
        "video_rmse": math.sqrt(fmean(((pred - gt) ** 2).tolist())),
        "video_wrae": 100.0 * math.fsum((weights * rel).tolist()) if len(rel) else nan,
        "n_sequences_without_gt": int((~has_gt).sum()),
    }


def frame_flows(rows: np.ndarray, length: int, interval: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Inflow and outflow of ids per frame pair ``(t - interval, t)``, ``t = 1 + interval, ...``.

    ``rows``: (frame, id, ...) with 1-based frames; ``length``: the sequence's number of frames.
    """
    if interval < 1:
        raise DataError(f"flows: interval must be >= 1, got {interval}.")
    rows = np.atleast_2d(np.asarray(rows, dtype=float)) if np.size(rows) else np.zeros((0, 2))
    frames = rows[:, 0].astype(np.int64)
    ids = rows[:, 1].astype(np.int64)
    present = [set() for _ in range(length + 1)]
    for f, i in zip(frames.tolist(), ids.tolist(), strict=True):
        if 1 <= f <= length:
            present[f].add(i)
    inflow, outflow = [], []
    for t in range(1 + interval, length + 1, interval):
        before, now = present[t - interval], present[t]
        inflow.append(len(now - before))
        outflow.append(len(before - now))
    return np.asarray(inflow, dtype=float), np.asarray(outflow, dtype=float)


def flow_metrics(
    gt_rows: list[np.ndarray], pred_rows: list[np.ndarray], lengths: list[int], interval: int = 1
) -> dict[str, float]:
    """MIAE and MOAE over the frame pairs of all sequences (see the module docs)."""
    if not (len(gt_rows) == len(pred_rows) == len(lengths)):
        raise DataError("flows: one GT and one predicted track set per sequence.")
    in_err, out_err = [], []
    for g, p, n in zip(gt_rows, pred_rows, lengths, strict=True):
        g_in, g_out = frame_flows(g, n, interval)
        p_in, p_out = frame_flows(p, n, interval)
        in_err.append(np.abs(p_in - g_in))
        out_err.append(np.abs(p_out - g_out))
    inflow = np.concatenate(in_err) if in_err else np.zeros(0)
    outflow = np.concatenate(out_err) if out_err else np.zeros(0)
    nan = float("nan")
    return {
        "video_miae": fmean(inflow.tolist()) if inflow.size else nan,
        "video_moae": fmean(outflow.tolist()) if outflow.size else nan,
    }
