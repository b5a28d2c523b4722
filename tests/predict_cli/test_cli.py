"""src/predict.py as a script and its config: a real checkpoint, globs, the blob baseline, errors."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dotloc.errors import CheckpointError, ConfigError, DataError
from dotloc.evaluation.prediction_files import read_prediction_file
from dotloc.inference.predict_task import run_predict

from .configs import predict_config
from .conftest import CKPT_THRESHOLD
from .helpers import write_rgb

ROOT = Path(__file__).resolve().parents[2]
SIZES = {"a.jpg": (192, 128), "seq/b.png": (150, 101)}  # (width, height), two sizes


def noise_images(folder: Path) -> Path:
    rng = np.random.default_rng(0)
    for name, (w, h) in SIZES.items():
        write_rgb(folder / name, rng.integers(0, 256, (h, w, 3), dtype=np.uint8))
    return folder


def run_script(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "OMP_NUM_THREADS": "2"}
    return subprocess.run(
        [sys.executable, str(ROOT / "src" / "predict.py"), *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def test_the_script_predicts_a_folder_of_two_sizes(tiny_checkpoint, tmp_path) -> None:
    images = noise_images(tmp_path / "imgs")
    out = tmp_path / "out"
    proc = run_script(
        f"ckpt={tiny_checkpoint}",
        f"input={images}",
        f"out={out}",
        f"hydra.run.dir={tmp_path / 'run'}",
        "batch_size=2",
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    brief = [line for line in proc.stdout.splitlines() if line.startswith("{")]
    assert json.loads(brief[-1])["n_images"] == 2 and f"outputs in {out}" in proc.stdout

    summary = json.loads((out / "summary.json").read_text())
    assert summary["detector"]["threshold"] == CKPT_THRESHOLD  # from the checkpoint
    assert summary["detector"]["device"] == "cpu" or "cuda" in summary["detector"]["device"]
    points = json.loads((out / "points.json").read_text())
    with open(out / "points.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    with open(out / "counts.csv", newline="") as fh:
        counts = {r["image"]: int(r["count"]) for r in csv.DictReader(fh)}
    assert set(points) == set(counts) == set(SIZES)
    assert sum(counts.values()) == len(rows) == summary["n_points"] > 0
    for name, (w, h) in SIZES.items():
        pts = np.array(points[name]["points"]).reshape(-1, 3)
        assert points[name]["count"] == counts[name] == len(pts)
        assert ((pts[:, 0] >= 0) & (pts[:, 0] < w) & (pts[:, 1] >= 0) & (pts[:, 1] < h)).all()
        assert (pts[:, 2] >= CKPT_THRESHOLD).all()
        loc = read_prediction_file(out / "loc" / f"{Path(name).stem}_loc.txt")
        np.testing.assert_array_equal(loc, pts)
        csv_pts = [
            [float(r["x"]), float(r["y"]), float(r["confidence"])]
            for r in rows
            if r["image"] == name
        ]
        np.testing.assert_array_equal(np.array(csv_pts).reshape(-1, 3), pts)
        assert (out / "overlays" / f"{Path(name).stem}.jpg").is_file()


def test_the_script_exits_with_status_2_and_names_a_missing_checkpoint(tmp_path) -> None:
    images = noise_images(tmp_path / "imgs")
    proc = run_script(
        f"ckpt={tmp_path / 'nope.ckpt'}",
        f"input={images}",
        f"out={tmp_path / 'o'}",
        f"hydra.run.dir={tmp_path / 'run'}",
        cwd=tmp_path,
    )
    assert proc.returncode == 2
    assert "error:" in proc.stderr and "nope.ckpt does not exist" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_a_glob_with_sliding_window_and_a_threshold_override(tiny_checkpoint, tmp_path) -> None:
    images = noise_images(tmp_path / "imgs")
    out = tmp_path / "out"
    cfg = predict_config(
        f"ckpt={tiny_checkpoint}",
        f"input={images}/**/*.png",
        f"out={out}",
        "strategy=sliding_window",
        "tiles=[2,2]",
        "threshold=0.7",
        "progress=false",
        "outputs.overlays=false",
    )
    summary = run_predict(cfg)
    assert summary["n_images"] == 1 and list(json.loads((out / "points.json").read_text())) == [
        "b.png"
    ]
    assert summary["detector"]["strategy"] == "sliding_window"
    assert summary["detector"]["tiles"] == (2, 2) or summary["detector"]["tiles"] == [2, 2]
    assert summary["detector"]["threshold"] == 0.7
    assert not (out / "overlays").exists()
    loc = read_prediction_file(out / "loc" / "b_loc.txt")
    assert (loc[:, 2] >= 0.7).all() and (loc[:, 0] < 150).all() and (loc[:, 1] < 101).all()


def test_the_blob_baseline_finds_dark_heads_without_a_checkpoint(tmp_path) -> None:
    image = np.full((60, 80, 3), 200, np.uint8)
    heads = [(20, 15), (60, 40), (40, 30)]
    yy, xx = np.mgrid[:60, :80]
    for x, y in heads:
        image[(xx - x) ** 2 + (yy - y) ** 2 <= 9] = 30
    path = write_rgb(tmp_path / "heads.png", image)
    cfg = predict_config(
        "baseline=blob",
        "blob.sigma=2.0",
        "blob.threshold=0.05",
        f"input={path}",
        f"out={tmp_path / 'o'}",
        "progress=false",
    )
    summary = run_predict(cfg)
    assert summary["detector"]["threshold"] == 0.05 and summary["n_points"] == 3
    got = read_prediction_file(tmp_path / "o" / "loc" / "heads_loc.txt")
    for x, y in heads:
        assert np.hypot(got[:, 0] - x, got[:, 1] - y).min() <= 1.0


@pytest.mark.parametrize(
    ("overrides", "error", "message"),
    [
        (["ckpt=x.ckpt"], ConfigError, "input is required"),
        (["input=IMG"], ConfigError, "exactly one of ckpt"),
        (["baseline=blob", "input=IMG", "strategy=tiles"], ConfigError, "does not apply"),
        (["baseline=blob", "input=IMG", "blob.sigma=-1"], ConfigError, "sigma must be > 0"),
        (["baseline=blob", "input=DIR/missing.png"], DataError, "missing.png' does not exist"),
        (["baseline=blob", "input=DIR/empty"], DataError, "no images found at .*empty"),
        (["ckpt=DIR/bad.ckpt", "input=IMG"], CheckpointError, "bad.ckpt"),
        (["ckpt=CKPT", "input=IMG", "strategy=diagonal"], ConfigError, "diagonal"),
        (["ckpt=CKPT", "input=IMG", "batch_size=0"], ConfigError, "batch_size"),
        (["ckpt=CKPT", "input=IMG", "half=true"], ConfigError, "half=True"),
    ],
)
def test_bad_options_raise_errors_naming_them(
    tiny_checkpoint, tmp_path, overrides, error, message
) -> None:
    write_rgb(tmp_path / "img.png", np.zeros((32, 32, 3), np.uint8))
    (tmp_path / "empty").mkdir()
    (tmp_path / "bad.ckpt").write_bytes(b"not a checkpoint")
    subst = {"IMG": str(tmp_path / "img.png"), "DIR": str(tmp_path), "CKPT": str(tiny_checkpoint)}
    resolved = []
    for o in overrides:
        for key, value in subst.items():
            o = o.replace(key, value)
        resolved.append(o)
    cfg = predict_config(*resolved, f"out={tmp_path / 'o'}", "progress=false")
    if "half=true" in overrides and __import__("torch").cuda.is_available():
        pytest.skip("half precision is valid on CUDA")
    with pytest.raises(error, match=message):
        run_predict(cfg)
