"""benchmarks/bench_tracking.py detection: recall, precision and calibration on tiny flights."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from dotloc.data.synthetic.flights import flight_config, write_flights
from dotloc.tracking.mot import read_gt_sequence
from tests.conftest import load_benchmark

FAR = (-100.0, -100.0)  # a false point farther than the radius from everyone


@pytest.fixture(scope="module")
def bench():
    return load_benchmark("bench_tracking")


@pytest.fixture(scope="module")
def flight_sets(tmp_path_factory) -> list[Path]:
    root = tmp_path_factory.mktemp("flight_sets")
    sets = []
    for name, n, seed in (("a", 2, 3), ("b", 1, 4)):
        write_flights(root / name, flight_config(n, seed=seed, image_size=(160, 96)), n_frames=3)
        sets.append(root / name)
    return sets


def gt_frames(root: Path) -> list[np.ndarray]:
    """Every frame's GT points (x, y), flights in name order."""
    out = []
    for seq in sorted(p for p in root.iterdir() if (p / "img1").is_dir()):
        out.extend(rows[:, 2:4] for rows in read_gt_sequence(seq).by_frame())
    return out


class MissOneAddOne:
    """Detects the GT of each frame in turn but its first person (0.9) and adds a false point
    (0.1) far from everyone."""

    def __init__(self, frames: list[np.ndarray]) -> None:
        self.frames = iter(frames)

    def __call__(self, images: list[np.ndarray]) -> list[np.ndarray]:
        assert len(images) == 1 and images[0].ndim == 3
        gt = next(self.frames)[1:]
        points = np.column_stack([gt, np.full(len(gt), 0.9)])
        return [np.vstack([points, [[*FAR, 0.1]]])]


def expected(frames: list[np.ndarray]) -> tuple[int, int, int]:
    people = sum(len(f) for f in frames)
    tp = sum(max(len(f) - 1, 0) for f in frames)
    return tp, len(frames), people - tp


def test_detection_scores_each_flight_set_and_flight(bench, flight_sets, capsys) -> None:
    all_frames = [f for root in flight_sets for f in gt_frames(root)]
    args = bench.parse_args(
        ["detection", "--flights", *map(str, flight_sets), "--ckpt", "unused.ckpt",
         "--n-boot", "50"]
    )  # fmt: skip
    result = bench.run_detection(args, detector=MissOneAddOne(all_frames))
    assert result["radius"] == 10.0 and len(result["flight_sets"]) == 2
    for root, fs in zip(flight_sets, result["flight_sets"], strict=True):
        frames = gt_frames(root)
        tp, fp, fn = expected(frames)
        assert tp > 0
        assert (fs["tp"], fs["fp"], fs["fn"]) == (tp, fp, fn)
        assert fs["recall"] == pytest.approx(tp / (tp + fn))
        assert fs["precision"] == pytest.approx(tp / (tp + fp))
        assert fs["points_per_frame"] == pytest.approx((tp + fp) / len(frames))
        assert fs["people_per_frame"] == pytest.approx((tp + fn) / len(frames))
        assert fs["auroc"] == pytest.approx(1.0)  # every true point at 0.9, every false at 0.1
        assert fs["ece"] == pytest.approx(0.1)  # |1 - 0.9| and |0 - 0.1| in every bin
        low, high = fs["recall_ci95"]["ci"]
        assert low <= fs["recall"] <= high and fs["recall_ci95"]["unit"] == "sequence"
        assert fs["recall_ci95"]["n_units"] == fs["n_flights"] == len(fs["per_flight"])
        assert sum(f["tp"] for f in fs["per_flight"]) == tp
        assert all(f["n_frames"] == 3 for f in fs["per_flight"])
    table = capsys.readouterr().out
    assert "| flight set / flight | frames |" in table
    assert table.count(f"**{flight_sets[0]}** (2 flights)") == 1
    assert table.count(f"**{flight_sets[1]}** (1 flight)") == 1
    assert table.count(f"| {flight_sets[0]} / ") == 2 and table.count(f"| {flight_sets[1]} / ") == 1


def test_detection_command_writes_json(bench, flight_sets, tmp_path, monkeypatch, capsys) -> None:
    frames = gt_frames(flight_sets[1])
    asked = []
    monkeypatch.setattr(
        bench,
        "checkpoint_detector",
        lambda ckpt, threshold=None: asked.append(threshold) or (MissOneAddOne(frames), {"threshold": 0.35}),
    )
    out = tmp_path / "detection.json"
    bench.main(
        ["detection", "--flights", str(flight_sets[1]), "--ckpt", "x.ckpt", "--radius", "5",
         "--n-boot", "20", "--json", str(out)]
    )  # fmt: skip
    result = json.loads(out.read_text())
    assert result["operating_threshold"] == 0.35 and result["radius"] == 5.0
    (fs,) = result["flight_sets"]
    assert (fs["tp"], fs["fp"], fs["fn"]) == expected(frames)
    assert len(fs["reliability"]) == 10 and fs["reliability"][9]["fraction_true"] == 1.0
    assert "operating threshold 0.35" in capsys.readouterr().out
    assert asked == [None]  # the checkpoint's own threshold
    bench.main(
        ["detection", "--flights", str(flight_sets[1]), "--ckpt", "x.ckpt", "--threshold", "0.45",
         "--n-boot", "20"]
    )  # fmt: skip
    assert asked == [None, 0.45]


def test_detection_refuses_frames_without_ground_truth(bench, tmp_path) -> None:
    import cv2

    (tmp_path / "frames").mkdir()
    cv2.imwrite(str(tmp_path / "frames" / "000001.jpg"), np.zeros((32, 48, 3), np.uint8))
    args = bench.parse_args(["detection", "--flights", str(tmp_path / "frames"), "--ckpt", "x"])
    with pytest.raises(SystemExit, match="frames: no sequence with gt/gt.txt"):
        bench.run_detection(args, detector=MissOneAddOne([]))


def test_detection_with_a_tiny_checkpoint(bench, flight_sets, tmp_path) -> None:
    """The command end to end: a random ResNet-18 checkpoint detects at its own threshold."""
    import torch

    import dotloc
    from dotloc.checkpoint import save_model_checkpoint

    torch.manual_seed(0)
    ckpt = tmp_path / "tiny.ckpt"
    save_model_checkpoint(
        ckpt,
        dotloc.build_model("resnet18", stem="pd", factor=4),
        {"mean": [0.4, 0.4, 0.4], "std": [0.2, 0.2, 0.2]},
        extra={"extraction": {"threshold": 0.3, "kernel": 3, "offset": 0.0, "refine": None}},
    )
    out = tmp_path / "detection.json"
    bench.main(
        ["detection", "--flights", str(flight_sets[1]), "--ckpt", str(ckpt), "--n-boot", "10",
         "--json", str(out)]
    )  # fmt: skip
    result = json.loads(out.read_text())
    assert result["operating_threshold"] == 0.3 and result["detector"]["kind"] == "checkpoint"
    (fs,) = result["flight_sets"]
    people = sum(len(f) for f in gt_frames(flight_sets[1]))
    assert fs["tp"] + fs["fn"] == people and fs["n_frames"] == 3
    assert fs["points_per_frame"] == pytest.approx((fs["tp"] + fs["fp"]) / 3)


def test_threshold_sweep_chooses_the_threshold_that_drops_false_points(bench, flight_sets, tmp_path, capsys) -> None:
    all_frames = [f for root in flight_sets for f in gt_frames(root)]
    out = tmp_path / "threshold.json"
    args = bench.parse_args(
        ["threshold", "--flights", *map(str, flight_sets), "--ckpt", "unused.ckpt",
         "--thresholds", "0.5", "0.05", "--json", str(out)]
    )  # fmt: skip
    result = bench.run_threshold(args, detector=MissOneAddOne(all_frames))
    # the false points sit at 0.1: at 0.5 precision is 1 and recall unchanged
    assert result["chosen_threshold"] == 0.5
    for root in flight_sets:
        tp, fp, fn = expected(gt_frames(root))
        low, high = result["flight_sets"][str(root)]
        assert (low["threshold"], low["tp"], low["fp"], low["fn"]) == (0.05, tp, fp, fn)
        assert (high["threshold"], high["tp"], high["fp"], high["fn"]) == (0.5, tp, 0, fn)
    assert "chosen (balanced): threshold 0.5" in capsys.readouterr().out


def test_thresholds_outside_0_1_are_refused_by_name(bench, flight_sets, capsys) -> None:
    for command in (
        ["threshold", "--thresholds", "0.3", "1.2"],
        ["threshold", "--thresholds", "0", "0.3"],  # the detector takes no threshold of 0
        ["detection", "--threshold", "-0.1"],
    ):
        with pytest.raises(SystemExit) as ended:
            bench.parse_args([*command[:1], "--flights", str(flight_sets[0]), "--ckpt", "x.ckpt", *command[1:]])
        assert ended.value.code == 2
        assert "outside (0, 1)" in capsys.readouterr().err
