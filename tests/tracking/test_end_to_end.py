"""A synthetic flight -> src/track.py -> src/eval_tracks.py, with stand-in detectors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from omegaconf import OmegaConf

from dotloc.data.synthetic.flights import flight_config, write_flights
from dotloc.errors import ConfigError
from dotloc.track.track_task import run_track
from dotloc.tracking.mot import read_gt_root, read_tracker_root

from .conftest import REPO


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    root = tmp_path_factory.mktemp("flight")
    write_flights(root, flight_config(n_flights=1, seed=5, image_size=(192, 128)), n_frames=6)
    return root


def _script(name, *args, cwd):
    cmd = [sys.executable, str(REPO / "src" / name), *args]
    return subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=cwd)


def test_track_then_eval_tracks(flight, tmp_path):
    out = tmp_path / "run"
    done = _script(
        "track.py",
        f"input={flight}",
        "detections=simulated",
        "tracker=dotloc_plus",
        "simulate.miss=0.0",
        "simulate.false_positives=0",
        "simulate.jitter=0.5",
        f"out={out}",
        f"paths.log_dir={tmp_path / 'logs'}",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    (gt,) = read_gt_root(flight)
    (tracks,) = read_tracker_root(out / "tracks", [gt])
    assert tracks.n_ids >= 1 and len(tracks.rows) > 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sequences"][gt.name]["n_frames"] == 6
    assert summary["sequences"][gt.name]["px_per_m"] > 0  # from seqinfo.ini's pxPerMetre
    assert (out / gt.name / "positions.csv").is_file()
    assert (out / gt.name / "annotated.mp4").is_file()
    own = json.loads((out / "metrics.json").read_text())
    done = _script(
        "eval_tracks.py",
        f"tracks={out / 'tracks'}",
        f"gt={flight}",
        f"out={tmp_path / 'ev'}",
        f"paths.log_dir={tmp_path / 'logs'}",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    metrics = json.loads((tmp_path / "ev" / "metrics.json").read_text())
    assert metrics["hota"] == pytest.approx(own["hota"])
    assert metrics["n_gt_ids"] == gt.n_ids and metrics["n_pred_ids"] == tracks.n_ids
    # perfect detections at 0.5 px: most of what the tracker outputs is right
    assert metrics["deta"] > 0.5


def test_blob_detector_and_norfair_in_process(flight, tmp_path):
    pytest.importorskip("norfair")
    cfg = OmegaConf.load(REPO / "conf" / "track.yaml")
    cfg.tracker = OmegaConf.load(REPO / "conf" / "tracker" / "norfair.yaml")
    cfg.input, cfg.out, cfg.baseline = str(flight), str(tmp_path / "r"), "blob"
    cfg.video.write_video = False
    summary = run_track(cfg)
    seq = next(iter(summary["sequences"].values()))
    assert seq["n_frames"] == 6 and "metrics" in summary
    assert summary["detections"]["kind"] == "baseline"


def test_stand_in_detector_perfect_tracks(flight, tmp_path):
    """An oracle detector: every GT point comes out as one track point (nothing lost)."""
    (gt,) = read_gt_root(flight)
    frames = gt.by_frame()

    def oracle(_frame, t):
        rows = frames[t - 1]
        return np.column_stack([rows[:, 2:4], np.ones(len(rows))])

    cfg = OmegaConf.load(REPO / "conf" / "track.yaml")
    cfg.tracker = OmegaConf.load(REPO / "conf" / "tracker" / "dotloc.yaml")
    cfg.tracker.max_distance = 60.0
    cfg.tracker.min_hits = 1
    cfg.input, cfg.out = str(flight), str(tmp_path / "o")
    cfg.video.outputs = False
    summary = run_track(cfg, detect_override=oracle)
    m = summary["metrics"]
    assert m["dets"] == m["gt_dets"] > 0
    assert m["deta"] > 0.95  # HOTA may pair close neighbours by association, below IoU 0.95


def test_track_errors(tmp_path):
    done = _script("track.py", f"paths.log_dir={tmp_path}", cwd=tmp_path)
    assert done.returncode != 0
    cfg = OmegaConf.load(REPO / "conf" / "track.yaml")
    cfg.tracker = {"name": "dotloc"}
    cfg.input, cfg.out, cfg.detections = str(tmp_path), str(tmp_path / "o"), "oracle"
    with pytest.raises(ConfigError, match="detections='oracle'"):
        run_track(cfg)
    (tmp_path / "frames").mkdir()
    done = _script(
        "track.py",
        f"input={tmp_path / 'frames'}",
        "detections=simulated",
        f"out={tmp_path / 'o2'}",
        f"paths.log_dir={tmp_path}",
        cwd=tmp_path,
    )
    assert done.returncode == 2 and "error: " in done.stderr and "no frames" in done.stderr
