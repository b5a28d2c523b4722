"""Tracking metrics against hand-computed values: TrackEval (HOTA, IDSW, IDF1, MOTA) on points
written as boxes, the DroneCrowd T-AP, and the flight-level counts."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from dotloc.errors import DataError
from dotloc.tracking.counts import flight_count_metrics, flow_metrics, frame_flows
from dotloc.tracking.evaluate import evaluate_tracks, write_report
from dotloc.tracking.mot import TrackSet, read_gt_root, write_gt_sequence, write_tracker_file
from dotloc.tracking.tap import track_ap, voc_ap
from dotloc.tracking.trackeval_metrics import run_trackeval

from .conftest import REPO


def _rows(frames, pid, x, y, conf=1.0):
    return [[f, pid, x, y, conf] for f in frames]


def test_split_track_hand_values():
    """One person, 4 frames; the tracker gives them id 1 then id 2 (one switch).

    DetA = 1; for every TP, TPA = 2, FNA = 2, FPA = 0, so AssA = 0.5 and HOTA = sqrt(0.5).
    IDF1 = 2 IDTP / (2 IDTP + IDFN + IDFP) = 4 / (4 + 2 + 2) = 0.5; MOTA = 1 - 1 / 4.
    """
    gt = TrackSet("s", 4, _rows([1, 2, 3, 4], 1, 100, 100))
    pred = TrackSet("s", 4, _rows([1, 2], 1, 100, 100) + _rows([3, 4], 2, 100, 100))
    (seq,), combined = run_trackeval([gt], [pred])
    assert seq.deta == pytest.approx(1.0)
    assert seq.assa == pytest.approx(0.5)
    assert seq.hota == pytest.approx(math.sqrt(0.5))
    assert seq.idsw == 1
    assert seq.idf1 == pytest.approx(0.5)
    assert seq.mota == pytest.approx(0.75)
    assert (seq.gt_ids, seq.pred_ids) == (1, 2)
    assert combined.hota == pytest.approx(seq.hota)


def test_offset_points_hand_values():
    """Predictions 5 px right of the truth: IoU of the 20 x 20 boxes = 15*20 / (800 - 300) = 0.6.

    HOTA's 19 IoU thresholds 0.05 .. 0.95: matched at the 12 up to 0.6, so HOTA = 12 / 19;
    CLEAR at IoU 0.5: every point a TP, MOTA 1 and MOTP 0.6.
    """
    gt = TrackSet("s", 3, _rows([1, 2, 3], 4, 50, 60) + _rows([1, 2, 3], 9, 200, 60))
    pred = TrackSet("s", 3, _rows([1, 2, 3], 1, 55, 60) + _rows([1, 2, 3], 2, 205, 60))
    (seq,), _ = run_trackeval([gt], [pred])
    assert seq.hota == pytest.approx(12 / 19)
    assert seq.mota == pytest.approx(1.0)
    assert seq.motp == pytest.approx(0.6)
    assert seq.idsw == 0
    # at a CLEAR threshold of 0.7 the same points are all misses and false positives
    (strict,), _ = run_trackeval([gt], [pred], threshold=0.7)
    assert strict.mota == pytest.approx(1 - (6 + 6) / 6)


def test_real_gt_against_itself_and_with_swaps(upcount_track_sample):
    gt = read_gt_root(upcount_track_sample)
    report = evaluate_tracks(gt, gt)
    m = report.metrics
    assert (m["hota"], m["mota"], m["idf1"], m["idsw"]) == (1.0, 1.0, 1.0, 0)
    assert (m["tr_mae"], m["tr_nmae"], m["t_map"]) == (0.0, 0.0, 100.0)
    assert (m["n_sequences"], m["n_gt_ids"], m["n_pred_ids"]) == (3, 59, 59)
    # swap the ids of k pairs of people from frame 100 on in 0048: 2 switches per pair
    g = gt[1]
    rows = g.rows.copy()
    late = rows[:, 0] >= 100
    pairs = [(a, b) for a, b in zip(g.ids[0:6:2], g.ids[1:6:2], strict=True)]
    for a, b in pairs:
        both = late & np.isin(rows[:, 1], [a, b])
        alive_a = set(rows[late & (rows[:, 1] == a), 0])
        alive_b = set(rows[late & (rows[:, 1] == b), 0])
        assert alive_a and alive_b, "each swapped person is seen after frame 100"
        rows[both, 1] = np.where(rows[both, 1] == a, b, a)
    swapped = [gt[0], TrackSet(g.name, g.length, rows), gt[2]]
    report = evaluate_tracks(gt, swapped)
    per = {r["sequence"]: r for r in report.per_sequence}
    assert report.metrics["idsw"] == 2 * len(pairs)
    assert per["0048"]["idsw"] == 2 * len(pairs)
    assert per["0035"]["idsw"] == 0 and per["0035"]["hota"] == 1.0
    assert per["0048"]["hota"] < 1.0 and report.metrics["deta"] == 1.0
    assert report.metrics["tr_mae"] == 0.0  # same number of ids


def test_track_ap_hand_case():
    """GT A and B, 10 frames each. Tracks (score): p1 (0.9) = A; p2 (0.8) = B in frame 1 only
    (overlap 1/10); p3 (0.5) = B in frames 2..10 (overlap 9/10).

    tau 0.10: TP TP FP -> AP 100. tau 0.15 and 0.20: TP FP TP -> recall .5 .5 1, precision
    1 .5 .667 -> AP = .5 * 1 + .5 * 2/3 = 83.33. T-mAP = (100 + 2 * 83.33) / 3.
    """
    frames = range(1, 11)
    gt = TrackSet("s", 10, _rows(frames, 1, 100, 100) + _rows(frames, 2, 300, 300))
    pred = TrackSet(
        "s",
        10,
        _rows(frames, 7, 103, 104, 0.9)  # 5 px away: within 25 px
        + _rows([1], 8, 300, 300, 0.8)
        + _rows(range(2, 11), 9, 300, 320, 0.5),
    )
    res = track_ap([gt], [pred])
    assert res.ap[0.10] == pytest.approx(100.0)
    assert res.ap[0.15] == pytest.approx(100 * (0.5 + 0.5 * 2 / 3))
    assert res.ap[0.20] == pytest.approx(100 * (0.5 + 0.5 * 2 / 3))
    assert res.t_map == pytest.approx((100 + 2 * 100 * (0.5 + 0.5 * 2 / 3)) / 3)
    assert (res.n_gt_tracks, res.n_pred_tracks) == (2, 3)
    # a point 26 px away never matches: p3 shifted to 326 gives no TP at any tau
    far = TrackSet("s", 10, _rows(range(2, 11), 9, 300, 326, 0.5))
    assert track_ap([gt], [far]).t_map == 0.0
    # the toolkit's 300-frame cut: GT B only after frame 5 with n_frames=5 is not a GT track
    assert track_ap([gt], [pred], n_frames=5).n_gt_tracks == 2
    late = TrackSet("s", 10, _rows(range(6, 11), 3, 0, 0))
    assert track_ap([late], [late], n_frames=5).n_gt_tracks == 0


def test_voc_ap():
    assert voc_ap(np.array([0.5, 1.0]), np.array([1.0, 1.0])) == pytest.approx(1.0)
    assert voc_ap(np.array([0.5, 0.5, 1.0]), np.array([1.0, 0.5, 2 / 3])) == pytest.approx(
        0.5 + 1 / 3
    )
    assert voc_ap(np.zeros(0), np.zeros(0)) == 0.0


def test_flight_counts_hand_values():
    m = flight_count_metrics([10, 20, 0], [12, 15, 3], [100, 300, 50])
    assert m["tr_mae"] == pytest.approx((2 + 5 + 3) / 3)
    assert m["tr_mae_std"] == pytest.approx(np.std([2, 5, 3]))
    assert m["tr_nmae"] == pytest.approx((0.2 + 0.25) / 2)
    assert m["video_rmse"] == pytest.approx(math.sqrt((4 + 25 + 9) / 3))
    assert m["video_wrae"] == pytest.approx(100 * (100 / 400 * 0.2 + 300 / 400 * 0.25))
    assert m["n_sequences_without_gt"] == 1
    with pytest.raises(DataError, match="no sequence"):
        flight_count_metrics([], [], [])


def test_inflow_outflow_hand_values():
    # GT: frame 1 {1, 2}, frame 2 {2, 3}, frame 3 {3}: inflow 1, 0; outflow 1, 1
    gt = np.array([[1, 1], [1, 2], [2, 2], [2, 3], [3, 3]], float)
    assert [a.tolist() for a in frame_flows(gt, 3)] == [[1.0, 0.0], [1.0, 1.0]]
    # prediction: frame 1 {7}, frame 2 {7, 8}, frame 3 {9}: inflow 1, 1; outflow 0, 2
    pred = np.array([[1, 7], [2, 7], [2, 8], [3, 9]], float)
    assert [a.tolist() for a in frame_flows(pred, 3)] == [[1.0, 1.0], [0.0, 2.0]]
    # a second sequence of 2 frames: GT inflow 2 outflow 0, predicted 0 and 0
    gt2 = np.array([[2, 1], [2, 2]], float)
    m = flow_metrics([gt, gt2], [pred, np.zeros((0, 5))], [3, 2])
    # pooled over the three pairs: inflow errors 0, 1, 2; outflow errors 1, 1, 0
    assert m["video_miae"] == pytest.approx(1.0)
    assert m["video_moae"] == pytest.approx(2 / 3)
    assert [a.tolist() for a in frame_flows(gt, 3, interval=2)] == [[1.0], [2.0]]
    with pytest.raises(DataError, match="interval"):
        frame_flows(gt, 3, interval=0)


def test_report_files(tmp_path):
    gt = TrackSet("a", 4, _rows([1, 2, 3, 4], 1, 100, 100))
    pred = TrackSet("a", 4, _rows([1, 2], 1, 100, 100) + _rows([3, 4], 2, 100, 100))
    report = evaluate_tracks([gt], [pred])
    paths = write_report(report, tmp_path)
    metrics = json.loads(paths["metrics_json"].read_text())
    for key in (
        "hota",
        "deta",
        "assa",
        "mota",
        "idf1",
        "idsw",
        "tr_mae",
        "tr_nmae",
        "n_sequences",
        "n_gt_ids",
        "n_pred_ids",
        "t_map",
        "t_ap_10",
        "video_wrae",
        "video_miae",
        "video_moae",
        "false_ids",
        "split_ids",
        "lost_gt_ids",
    ):
        assert key in metrics
    assert metrics["idsw"] == 1 and metrics["tr_mae"] == 1.0 and metrics["tr_nmae"] == 1.0
    lines = paths["per_sequence_csv"].read_text().splitlines()
    assert lines[0].startswith("sequence,n_frames,gt_ids,pred_ids,count_error,hota")
    assert lines[1].startswith("a,4,1,2,1,0.707107")


def test_eval_tracks_script(tmp_path):
    gt = TrackSet("seq1", 4, _rows([1, 2, 3, 4], 1, 100, 100) + _rows([1, 2, 3, 4], 2, 30, 30))
    write_gt_sequence(tmp_path / "gt", gt)
    write_tracker_file(tmp_path / "tracks" / "seq1.txt", gt)
    cmd = [
        sys.executable,
        str(REPO / "src" / "eval_tracks.py"),
        f"tracks={tmp_path / 'tracks'}",
        f"gt={tmp_path / 'gt'}",
        f"out={tmp_path / 'out'}",
        f"paths.log_dir={tmp_path / 'logs'}",
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert metrics["hota"] == 1.0 and metrics["n_gt_ids"] == 2
    (tmp_path / "tracks" / "seq1.txt").unlink()
    cmd.append("overwrite=true")  # the same out= again: the missing file is the error
    done = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=tmp_path)
    assert done.returncode == 2
    assert "error: " in done.stderr and "seq1.txt" in done.stderr
