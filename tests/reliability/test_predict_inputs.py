"""src/predict.py and src/eval.py on hostile inputs and outputs.

Images that differ only in extension, an output folder inside the input folder, an ``out=``
that is a file, a full disk, out-of-range extraction options and images smaller than a mask
cell: every one gives its own outputs or a clear error, never lost or misread data.
"""

from __future__ import annotations

import csv
import json
import logging
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

import dotloc
from dotloc.checkpoint import save_model_checkpoint
from dotloc.errors import ConfigError, DataError, DiskFullError
from dotloc.evaluation.prediction_files import read_prediction_file
from dotloc.inference.detectors import ModelDetector, build_detector
from dotloc.inference.predict_files import predict_images
from dotloc.inference.predict_task import run_predict
from tests.conftest import NORMALIZATION, PeakModel
from tests.predict_cli.configs import predict_config
from tests.predict_cli.helpers import write_rgb

ROOT = Path(__file__).resolve().parents[2]


def blocks(width: int, height: int, cells: list[tuple[int, int]]) -> np.ndarray:
    """A black frame with a white 4 x 4 block filling each mask cell (column, row) of f = 4:
    PeakModel finds exactly the points (4 * column, 4 * row), also after JPEG."""
    image = np.zeros((height, width, 3), np.uint8)
    for col, row in cells:
        image[4 * row : 4 * row + 4, 4 * col : 4 * col + 4] = 255
    return image


def detector(**options) -> ModelDetector:
    return ModelDetector(PeakModel(factor=4).eval(), **options)


def counts_csv(out: Path) -> dict[str, int]:
    with open(out / "counts.csv", newline="") as fh:
        return {row["image"]: int(row["count"]) for row in csv.DictReader(fh)}


@pytest.fixture(scope="module")
def checkpoints(tmp_path_factory) -> dict[str, Path]:
    """A tiny random resnet18 / PD / f=4 checkpoint, and one whose saved threshold is 1.5."""
    torch.manual_seed(0)
    model = dotloc.build_model("resnet18", stem="pd", factor=4).eval()
    folder = tmp_path_factory.mktemp("ckpts")
    paths = {"good": folder / "good.ckpt", "saved_1.5": folder / "saved.ckpt"}
    save_model_checkpoint(paths["good"], model, NORMALIZATION)
    save_model_checkpoint(
        paths["saved_1.5"], model, NORMALIZATION, extra={"extraction": {"threshold": 1.5}}
    )
    return paths


def run_script(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    return subprocess.run(
        [sys.executable, str(ROOT / "src" / "predict.py"), "progress=false", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


# ---- item 3: names that collide ------------------------------------------------------------


def test_images_differing_only_in_extension_keep_their_own_outputs(tmp_path) -> None:
    write_rgb(tmp_path / "in" / "a.jpg", blocks(64, 48, [(2, 2)]))
    write_rgb(tmp_path / "in" / "a.png", blocks(64, 48, [(2, 2), (10, 9)]))
    write_rgb(tmp_path / "in" / "b.png", blocks(64, 48, []))
    out = tmp_path / "out"
    result = predict_images(detector(), tmp_path / "in", out, progress=False)

    assert result.counts == counts_csv(out) == {"a.jpg": 1, "a.png": 2, "b.png": 0}
    loc = {p.name: sorted(read_prediction_file(p)[:, :2].tolist()) for p in (out / "loc").iterdir()}
    assert loc == {
        "a.jpg_loc.txt": [[8.0, 8.0]],
        "a.png_loc.txt": [[8.0, 8.0], [40.0, 36.0]],
        "b.png_loc.txt": [],
    }
    assert sorted(p.name for p in (out / "overlays").iterdir()) == [
        "a.jpg.jpg",
        "a.png.jpg",
        "b.png.jpg",
    ]


def test_names_equal_but_for_case_are_refused_naming_both(tmp_path) -> None:
    """On a case-insensitive disk (macOS, Windows) A.png and a.png would share their outputs."""
    write_rgb(tmp_path / "in" / "A.png", blocks(32, 32, [(1, 1)]))
    write_rgb(tmp_path / "in" / "a.png", blocks(32, 32, []))
    with pytest.raises(DataError, match=r"A\.png.*a\.png.*rename"):
        predict_images(detector(), tmp_path / "in", tmp_path / "out", progress=False)


def test_the_same_file_twice_in_a_list_is_refused(tmp_path) -> None:
    image = write_rgb(tmp_path / "x.png", blocks(32, 32, [(1, 1)]))
    with pytest.raises(DataError, match=r"x\.png.*twice"):
        predict_images(detector(), [image, image], tmp_path / "out", progress=False)


# ---- item 8: the output folder inside the input folder -------------------------------------


@pytest.mark.parametrize("where", ["inside", "same"])
def test_a_second_run_never_reads_the_first_runs_outputs(tmp_path, where, caplog) -> None:
    images = tmp_path / "in"
    write_rgb(images / "a.png", blocks(64, 48, [(2, 2)]))
    write_rgb(images / "seq" / "b.png", blocks(64, 48, [(3, 3), (8, 8)]))
    out = images / "out" if where == "inside" else images
    cfg = predict_config(f"input={images}", f"out={out}", "progress=false", "overwrite=true")
    first = run_predict(cfg, detector=detector())
    second = run_predict(cfg, detector=detector())
    assert first["n_images"] == second["n_images"] == 2
    assert counts_csv(out) == {"a.png": 1, "seq/b.png": 2}
    # a third run into another folder leaves the first run's overlays out, and says so
    with caplog.at_level(logging.WARNING, logger="dotloc"):
        third = run_predict(
            predict_config(f"input={images}", f"out={images / 'other'}", "progress=false"),
            detector=detector(),
        )
    assert third["n_images"] == 2
    assert "overlays" in caplog.text and "earlier predict run" in caplog.text


def test_an_input_holding_only_earlier_outputs_is_an_error(tmp_path) -> None:
    images = tmp_path / "in"
    write_rgb(images / "a.png", blocks(64, 48, [(2, 2)]))
    run_predict(
        predict_config(f"input={images}", f"out={images / 'run1'}", "progress=false"),
        detector=detector(),
    )
    with pytest.raises(DataError, match=r"only the outputs of earlier predict runs"):
        run_predict(
            predict_config(
                f"input={images / 'run1'}", f"out={tmp_path / 'o'}", "progress=false"
            ),
            detector=detector(),
        )


def test_an_out_holding_an_earlier_run_is_refused_unless_overwrite(tmp_path) -> None:
    """Stale loc/ files of another input would be mixed with the new ones."""
    write_rgb(tmp_path / "in1" / "x.png", blocks(32, 32, [(1, 1)]))
    write_rgb(tmp_path / "in2" / "y.png", blocks(32, 32, [(1, 1)]))
    out = tmp_path / "out"
    run_predict(
        predict_config(f"input={tmp_path / 'in1'}", f"out={out}", "progress=false"),
        detector=detector(),
    )
    with pytest.raises(ConfigError, match=r"already holds the outputs of a predict run.*overwrite"):
        run_predict(
            predict_config(f"input={tmp_path / 'in2'}", f"out={out}", "progress=false"),
            detector=detector(),
        )
    run_predict(
        predict_config(
            f"input={tmp_path / 'in2'}", f"out={out}", "progress=false", "overwrite=true"
        ),
        detector=detector(),
    )
    assert sorted(p.name for p in (out / "loc").iterdir()) == ["y_loc.txt"]
    assert sorted(p.name for p in (out / "overlays").iterdir()) == ["y.jpg"]
    assert counts_csv(out) == {"y.png": 1}


# ---- item 18: out= a file, a full disk -----------------------------------------------------


@pytest.mark.parametrize("target", ["file", "below_a_file"])
def test_out_naming_a_file_is_a_config_error(tmp_path, target) -> None:
    write_rgb(tmp_path / "a.png", blocks(32, 32, [(1, 1)]))
    (tmp_path / "taken").write_text("keep me\n")
    out = tmp_path / "taken" if target == "file" else tmp_path / "taken" / "sub"
    cfg = predict_config(f"input={tmp_path / 'a.png'}", f"out={out}", "progress=false")
    with pytest.raises(ConfigError, match=r"out=.*taken.* is a file"):
        run_predict(cfg, detector=detector())
    assert (tmp_path / "taken").read_text() == "keep me\n"


@pytest.mark.parametrize(
    "full", ["loc/a_loc.txt", "overlays/a.jpg", "points.csv", "points.json", "summary.json"]
)
def test_a_full_disk_is_named_with_the_file_and_bytes(tmp_path, full) -> None:
    write_rgb(tmp_path / "in" / "a.png", blocks(64, 48, [(2, 2), (5, 5)]))
    out = tmp_path / "out"
    (out / full).parent.mkdir(parents=True, exist_ok=True)
    (out / full).symlink_to("/dev/full")  # every write to it fails with ENOSPC
    cfg = predict_config(f"input={tmp_path / 'in'}", f"out={out}", "progress=false")
    with pytest.raises(DiskFullError) as info:
        run_predict(cfg, detector=detector())
    message = str(info.value)
    assert "disk is full" in message and str(out / full) in message
    assert re.search(r"\(\d[\d.]* (bytes|kB)\) failed", message) and "permission" not in message


def test_eval_outputs_on_a_full_disk_name_the_file(tmp_path) -> None:
    from dotloc.eval.outputs import write_outputs
    from dotloc.evaluation.frames import Frame
    from dotloc.evaluation.results import score_frames

    frames = [Frame("s", 1, np.array([[4.0, 4.0]]), np.array([[4.0, 4.0, 0.9]]), name="s_1")]
    result = score_frames(frames, None, "toolkit", False, {"label": "x"})
    (tmp_path / "predictions").mkdir()
    (tmp_path / "predictions" / "s_1_loc.txt").symlink_to("/dev/full")
    with pytest.raises(DiskFullError, match=r"s_1_loc\.txt \(\d+ bytes\).*disk is full"):
        write_outputs(result, tmp_path)
    (tmp_path / "taken").write_text("x")
    with pytest.raises(ConfigError, match=r"taken.* is a file"):
        write_outputs(result, tmp_path / "taken")


# ---- item 6: extraction options out of range ----------------------------------------------


@pytest.mark.parametrize("value", [1.5, 1.0, 0.0, -0.2, float("nan"), float("inf")])
def test_a_threshold_outside_0_1_is_refused(checkpoints, value) -> None:
    with pytest.raises(ConfigError, match=r"threshold=.*between 0 and 1"):
        build_detector(ckpt=checkpoints["good"], threshold=value, device="cpu")


def test_a_checkpoints_saved_threshold_is_checked_too(checkpoints) -> None:
    with pytest.raises(ConfigError, match=r"saved\.ckpt.*threshold 1\.5.*threshold=0\.2"):
        build_detector(ckpt=checkpoints["saved_1.5"], device="cpu")
    _, info = build_detector(ckpt=checkpoints["saved_1.5"], threshold=0.3, device="cpu")
    assert info["threshold"] == 0.3


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("kernel", 4, r"kernel=4.*odd"),
        ("kernel", 0, r"kernel=0.*odd"),
        ("offset", "middle", r"offset='middle'.*center"),
        ("offset", float("nan"), r"offset=nan"),
        ("refine", "cubic", r"refine='cubic'.*quadratic"),
    ],
)
def test_other_extraction_options_are_checked_before_any_image(
    checkpoints, option, value, message
) -> None:
    with pytest.raises(ConfigError, match=message):
        build_detector(ckpt=checkpoints["good"], device="cpu", **{option: value})


def test_extraction_options_given_to_the_blob_baseline_are_refused() -> None:
    with pytest.raises(ConfigError, match=r"threshold=0\.5.*blob\.threshold"):
        build_detector(baseline="blob", threshold=0.5)


def test_the_scripts_end_a_bad_threshold_with_status_2(checkpoints, tmp_path) -> None:
    write_rgb(tmp_path / "a.png", blocks(32, 32, [(1, 1)]))
    proc = run_script(
        f"ckpt={checkpoints['good']}",
        f"input={tmp_path / 'a.png'}",
        f"out={tmp_path / 'out'}",
        f"hydra.run.dir={tmp_path / 'run'}",
        "threshold=1.5",
        cwd=tmp_path,
    )
    assert proc.returncode == 2, proc.stderr
    assert "error: threshold=1.5" in proc.stderr and "Traceback" not in proc.stderr


def test_eval_refuses_a_bad_threshold_before_reading_data(checkpoints, tmp_path) -> None:
    from dotloc.eval.eval_task import run_eval
    from tests.eval_cli.conftest import compose_eval

    cfg = compose_eval(
        [f"ckpt={checkpoints['good']}", "threshold=-1", f"paths.data_dir={tmp_path / 'none'}"],
        tmp_path / "run",
    )
    with pytest.raises(ConfigError, match=r"threshold=-1"):
        run_eval(cfg)


# ---- item 12: images smaller than a mask cell ----------------------------------------------


@pytest.mark.parametrize("size", [(1, 1), (3, 2), (2, 5), (5, 3), (7, 6)])
@pytest.mark.parametrize(
    "options",
    [
        {},
        {"offset": "center"},
        {"offset": "center", "refine": "quadratic"},
        {"refine": "softargmax"},
        {"input_size": (64, 64), "offset": "center"},
    ],
    ids=["corner", "center", "quadratic", "softargmax", "resized"],
)
def test_tiny_images_give_points_inside_them(size, options) -> None:
    width, height = size
    image = np.full((height, width, 3), 255, np.uint8)
    if width * height > 1:
        image[0, 0] = 0  # not flat, so that sub-cell refinement moves the point
    points = detector(threshold=0.01, **options)([image])[0]
    assert len(points) >= 1
    assert (points[:, 0] >= 0).all() and (points[:, 0] <= width - 1).all(), points
    assert (points[:, 1] >= 0).all() and (points[:, 1] <= height - 1).all(), points


def test_a_real_network_on_a_1x1_and_a_3x2_image(checkpoints, tmp_path) -> None:
    write_rgb(tmp_path / "in" / "one.png", np.full((1, 1, 3), 200, np.uint8))
    write_rgb(tmp_path / "in" / "three.png", np.full((2, 3, 3), 90, np.uint8))
    cfg = predict_config(
        f"ckpt={checkpoints['good']}",
        f"input={tmp_path / 'in'}",
        f"out={tmp_path / 'out'}",
        "progress=false",
        "device=cpu",
        "threshold=0.0001",
        "offset=center",
        "refine=quadratic",
    )
    run_predict(cfg)
    points = json.loads((tmp_path / "out" / "points.json").read_text())
    for name, (width, height) in {"one.png": (1, 1), "three.png": (3, 2)}.items():
        pts = np.array(points[name]["points"]).reshape(-1, 3)
        assert len(pts) == 1  # one mask cell: one peak
        assert 0 <= pts[0, 0] <= width - 1 and 0 <= pts[0, 1] <= height - 1, pts


def test_a_blob_threshold_of_1_or_more_is_refused(tmp_path) -> None:
    """The DoG response of grey levels / 255 stays below 1: such a threshold finds nothing."""
    from dotloc.eval.evaluate import evaluate_blob

    with pytest.raises(ConfigError, match=r"blob\.threshold=1\.5.*below 1"):
        build_detector(baseline="blob", blob={"threshold": 1.5})
    with pytest.raises(ConfigError, match=r"blob\.thresholds holds 2.*below 1"):
        evaluate_blob({"dataset": "synthetic"}, blob={"thresholds": [0.02, 2]})


def test_an_image_too_small_for_the_tiles_is_named(tmp_path) -> None:
    write_rgb(tmp_path / "in" / "big.png", blocks(64, 48, [(2, 2)]))
    write_rgb(tmp_path / "in" / "tiny.png", blocks(3, 2, []))
    with pytest.raises(ConfigError, match=r"Cannot cut 3 pixels.*tiny\.png"):
        predict_images(
            detector(strategy="sliding_window", tiles=(4, 4)),
            tmp_path / "in",
            tmp_path / "out",
            batch_size=1,
            progress=False,
        )


def test_eval_refuses_two_images_sharing_a_prediction_file(tmp_path) -> None:
    from dotloc.eval.outputs import write_outputs
    from dotloc.evaluation.frames import Frame
    from dotloc.evaluation.results import score_frames

    gt, pred = np.array([[4.0, 4.0]]), np.array([[4.0, 4.0, 0.9]])
    frames = [Frame("s1", 1, gt, pred, name="0001"), Frame("s2", 1, gt, pred, name="0001")]
    result = score_frames(frames, None, "toolkit", False, {"label": "x"})
    with pytest.raises(DataError, match=r"s1/1 and s2/1 share the stem '0001'"):
        write_outputs(result, tmp_path / "run")
    assert not (tmp_path / "run" / "predictions").exists()
    write_outputs(result, tmp_path / "run", predictions=False)  # the metrics need no names
    assert (tmp_path / "run" / "metrics.json").is_file()
