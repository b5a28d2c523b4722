"""predict_images: exact points in original pixels, every output file, mixed sizes, errors."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch

from dotloc.errors import CheckpointError, ConfigError, DataError
from dotloc.evaluation.prediction_files import read_prediction_file
from dotloc.inference.detectors import ModelDetector, build_detector
from dotloc.inference.predict_files import predict_images
from tests.conftest import PeakModel, dot_image, expected_points, sorted_xy

from .helpers import write_rgb

# Two sizes in one folder (one not a multiple of the factor), and a subfolder.
DOTS = {
    "big.png": (200, 120, [(10, 6), (104, 60), (190, 112), (50, 100)]),
    "sub/small.png": (90, 62, [(2, 2), (44, 30), (86, 58)]),
    "sub/tiny.png": (200, 120, [(150, 20)]),
    "zero.png": (90, 62, []),
}


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    for name, (w, h, dots) in DOTS.items():
        write_rgb(tmp_path / "imgs" / name, dot_image(w, h, dots, size=2))
    return tmp_path / "imgs"


def read_outputs(out: Path) -> tuple[dict, dict, dict]:
    """points.csv, points.json and counts.csv as {image: ...}."""
    from_csv: dict[str, list] = {}
    with open(out / "points.csv", newline="") as fh:
        for row in csv.DictReader(fh):
            from_csv.setdefault(row["image"], []).append(
                [float(row["x"]), float(row["y"]), float(row["confidence"])]
            )
    from_json = json.loads((out / "points.json").read_text())
    with open(out / "counts.csv", newline="") as fh:
        counts = {r["image"]: int(r["count"]) for r in csv.DictReader(fh)}
    return from_csv, from_json, counts


@pytest.mark.parametrize(
    "options",
    [
        {"strategy": "full"},
        {"strategy": "sliding_window", "tiles": (2, 2)},
        {"strategy": "full", "input_size": (100, 60), "scale": 0.5},
    ],
    ids=["full", "sliding_window", "resized"],
)
def test_points_are_in_original_pixels_and_all_files_agree(folder, tmp_path, options) -> None:
    options = dict(options)
    scale = options.pop("scale", 1.0)
    model = PeakModel(factor=4).eval()
    detector = ModelDetector(model, threshold=0.001 if scale != 1 else 0.2, batch_size=3, **options)
    out = tmp_path / "out"
    result = predict_images(detector, folder, out, batch_size=3, workers=2, progress=False)

    assert result.n_images == 4 and not result.skipped
    from_csv, from_json, counts = read_outputs(out)
    assert counts == {name: len(d[2]) for name, d in DOTS.items()} == result.counts
    assert result.n_points == sum(counts.values())
    for name, (w, h, dots) in DOTS.items():
        got_json = np.array(from_json[name]["points"]).reshape(-1, 3)
        assert from_json[name]["count"] == len(dots)
        if scale == 1:
            np.testing.assert_array_equal(sorted_xy(got_json), expected_points(dots))
        elif (w, h) == (200, 120):  # exactly halved to 100 x 60, then scaled back by 2
            np.testing.assert_array_equal(sorted_xy(got_json), expected_points(dots, 4, scale))
        else:  # 90 x 62 stretched to 100 x 60: blurred, so only within a cell of the dot
            np.testing.assert_allclose(sorted_xy(got_json), sorted_xy(np.array(dots)), atol=5)
        stem = Path(name).stem
        loc = read_prediction_file(out / "loc" / f"{stem}_loc.txt")
        np.testing.assert_array_equal(loc, got_json)  # same rows, same order, same floats
        np.testing.assert_array_equal(np.array(from_csv.get(name, [])).reshape(-1, 3), got_json)
        assert ((got_json[:, 0] >= 0) & (got_json[:, 0] < w)).all()
        assert ((got_json[:, 1] >= 0) & (got_json[:, 1] < h)).all()
        overlay = cv2.imread(str(out / "overlays" / f"{stem}.jpg"))
        assert overlay.shape == (h, w, 3)
    assert set(result.outputs) == {
        "counts_csv",
        "points_csv",
        "points_json",
        "loc_dir",
        "overlays_dir",
    }


def test_equal_sizes_are_batched_and_mixed_sizes_still_work(folder, tmp_path) -> None:
    model = PeakModel().eval()
    predict_images(
        ModelDetector(model, batch_size=4),
        folder,
        tmp_path / "o",
        batch_size=4,
        workers=0,
        overlays=False,
        progress=False,
    )
    # big (200x120), sub/small (90x62), sub/tiny (200x120), zero (90x62): grouped by size
    assert sorted(model.batches) == [2, 2]
    _, _, counts = read_outputs(tmp_path / "o")
    assert list(counts) == sorted(DOTS)  # files keep the input's order
    model.calls.clear()
    same = sorted(folder.rglob("*.png"))
    same = [p for p in same if p.name in ("big.png", "tiny.png")]
    predict_images(ModelDetector(model, batch_size=4), same, tmp_path / "o2", progress=False)
    assert model.batches == [2]


def test_overlays_show_red_dots_where_the_points_are(tmp_path) -> None:
    path = write_rgb(tmp_path / "one.png", dot_image(64, 48, [(32, 24)], size=2))
    predict_images(ModelDetector(PeakModel().eval()), path, tmp_path / "o", progress=False)
    overlay = cv2.imread(str(tmp_path / "o" / "overlays" / "one.jpg"))
    b, g, r = overlay[24, 32].astype(int)
    assert r > 200 and g < 80 and b < 80  # a red dot on the point
    assert (tmp_path / "o" / "loc" / "one_loc.txt").read_text() != ""


def test_outputs_can_be_turned_off_and_repeated_stems_mirror_folders(tmp_path) -> None:
    write_rgb(tmp_path / "in" / "a" / "0001.png", dot_image(32, 32, [(8, 8)], size=2))
    write_rgb(tmp_path / "in" / "b" / "0001.png", dot_image(32, 32, [(16, 16), (4, 4)], size=2))
    out = tmp_path / "out"
    result = predict_images(
        ModelDetector(PeakModel().eval()),
        tmp_path / "in",
        out,
        csv_points=False,
        json_points=False,
        overlays=False,
        progress=False,
    )
    assert result.counts == {"a/0001.png": 1, "b/0001.png": 2}
    assert not (out / "points.csv").exists() and not (out / "points.json").exists()
    assert not (out / "overlays").exists()
    assert len(read_prediction_file(out / "loc" / "a" / "0001_loc.txt")) == 1
    assert len(read_prediction_file(out / "loc" / "b" / "0001_loc.txt")) == 2


def test_an_unreadable_image_stops_with_its_name_or_is_skipped_and_listed(tmp_path) -> None:
    write_rgb(tmp_path / "in" / "good.png", dot_image(32, 32, [(8, 8)], size=2))
    (tmp_path / "in" / "broken.jpg").write_bytes(b"\xff\xd8\xff\xe0 not really a jpeg")
    detector = ModelDetector(PeakModel().eval())
    with pytest.raises(DataError, match="broken.jpg"):
        predict_images(detector, tmp_path / "in", tmp_path / "o1", progress=False)
    result = predict_images(
        detector, tmp_path / "in", tmp_path / "o2", skip_unreadable=True, progress=False
    )
    assert result.counts == {"good.png": 1}
    assert list(result.skipped) == ["broken.jpg"] and "broken.jpg" in result.skipped["broken.jpg"]
    assert json.loads((tmp_path / "o2" / "points.json").read_text())["good.png"]["count"] == 1


def test_build_detector_takes_the_checkpoints_threshold_and_checks_options(
    tiny_checkpoint, tmp_path
) -> None:
    from .conftest import CKPT_THRESHOLD

    detector, info = build_detector(ckpt=tiny_checkpoint, device="auto")
    assert detector.options["threshold"] == CKPT_THRESHOLD == info["threshold"]
    cuda = torch.cuda.is_available()
    assert info["device"] == ("cuda" if cuda else "cpu") and info["half"] is cuda
    detector, info = build_detector(ckpt=tiny_checkpoint, threshold=0.9, tiles=[2, 3])
    assert detector.options["threshold"] == 0.9 and detector.options["tiles"] == (2, 3)
    with pytest.raises(ConfigError, match="exactly one of ckpt"):
        build_detector()
    with pytest.raises(ConfigError, match="got ckpt, baseline"):
        build_detector(ckpt=tiny_checkpoint, baseline="blob")
    with pytest.raises(ConfigError, match="baseline='sift' is not known"):
        build_detector(baseline="sift")
    with pytest.raises(ConfigError, match="does not apply to baseline=blob"):
        build_detector(baseline="blob", strategy="sliding_window")
    with pytest.raises(CheckpointError, match="missing.ckpt does not exist"):
        build_detector(ckpt=tmp_path / "missing.ckpt")
    if not torch.cuda.is_available():
        with pytest.raises(ConfigError, match="CUDA is not available"):
            build_detector(ckpt=tiny_checkpoint, device="cuda")


def test_an_onnx_graph_of_fixed_size_gets_inputs_resized_to_it(tmp_path) -> None:
    from dotloc.inference.predict_task import run_predict

    from .helpers import write_bright_cell_onnx

    onnx_path = write_bright_cell_onnx(tmp_path / "cells.onnx", height=64, width=96)
    exact = [(8, 4), (50, 30), (90, 60)]
    double = [(16, 8), (100, 60), (180, 120)]  # even, so halving keeps each 2x2 block whole
    write_rgb(tmp_path / "in" / "exact.png", dot_image(96, 64, exact, size=2))
    write_rgb(tmp_path / "in" / "double.png", dot_image(192, 128, double, size=2))
    summary = run_predict(
        {
            "onnx": str(onnx_path),
            "input": str(tmp_path / "in"),
            "out": str(tmp_path / "o"),
            "threshold": 0.001,
            "progress": False,
        }
    )
    assert summary["detector"]["kind"] == "onnx"
    assert summary["detector"]["input_size"] == [96, 64]
    points = json.loads((tmp_path / "o" / "points.json").read_text())
    np.testing.assert_array_equal(sorted_xy(points["exact.png"]["points"]), expected_points(exact))
    np.testing.assert_array_equal(sorted_xy(points["double.png"]["points"]), expected_points(double, 4, 0.5))
