"""``src/track.py``: detect, track and count people in videos / frame folders / sequences.

Per sequence: the tracker of ``conf/tracker/`` (:func:`~dotloc.tracking.trackers.build_tracker`)
runs in :func:`~dotloc.tracking.run.track_sequence`, through the
:class:`~dotloc.tracking.video_counter.VideoCounter` that ``src/predict.py`` runs on a video
too, and its :class:`~dotloc.tracking.track_log.TrackLog` gives the tracks file
(``tracks/<seq>.txt``), stitched when ``tracker.stitch.enabled``.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from dotloc.errors import ConfigError, DataError
from dotloc.inference.predict_task import detector_from_config
from dotloc.tracking.evaluate import evaluate_tracks, write_report
from dotloc.tracking.mot import TrackSet, write_tracker_file
from dotloc.tracking.run import Sequence, open_sequences, track_sequence
from dotloc.tracking.simulate import DetectionNoise, simulate_frame
from dotloc.tracking.trackers import build_tracker, stitch_options
from dotloc.tracking.video_counter import VideoCounter
from dotloc.video.camera import DJI_MINI_2_FOCAL_PX, ground_px_per_metre

log = logging.getLogger("dotloc")
DETECTIONS = ("model", "simulated")


def _plain(node: Any) -> Any:
    return OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else node


def _output_dir(cfg: DictConfig) -> Path:
    if cfg.get("out"):
        return Path(str(cfg.out)).expanduser()
    return Path(str(cfg.paths.output_dir))


def _model_detector(cfg: DictConfig) -> tuple[Any, dict[str, Any]]:
    detector, info = detector_from_config(cfg)

    def detect(frame_bgr: np.ndarray, _t: int) -> np.ndarray:
        return detector([np.ascontiguousarray(frame_bgr[:, :, ::-1])])[0]

    return detect, info


def _simulated_detector(cfg: DictConfig, seq: Sequence) -> Any:
    if seq.gt is None or seq.size is None:
        raise ConfigError(
            f"detections=simulated needs ground truth: sequence {seq.name!r} has no gt/gt.txt "
            "(give a MOTChallenge sequence folder as input)."
        )
    noise = DetectionNoise(**(_plain(cfg.get("simulate")) or {}))
    by_frame = seq.gt.by_frame()
    size = seq.size

    def detect(_frame: np.ndarray, t: int) -> np.ndarray:
        rows = by_frame[t - 1] if t <= len(by_frame) else np.zeros((0, 5))
        return simulate_frame(rows, size, noise, t)

    return detect


def _scale(cfg: DictConfig, seq: Sequence) -> float | None:
    """Ground pixels per metre of the sequence: seqinfo's pxPerMetre, else focal / altitude
    (``focal_px``, by default the DJI Mini 2's at 4K: :mod:`dotloc.video.camera`)."""
    if seq.px_per_m:
        return float(seq.px_per_m)
    altitude = cfg.get("altitude_m") or seq.altitude_m
    if altitude:
        return ground_px_per_metre(float(altitude), float(cfg.get("focal_px") or DJI_MINI_2_FOCAL_PX))
    return None


def _counter(cfg: DictConfig, tracker: Any, fps: float) -> Any:
    video = _plain(cfg.get("video")) or {}
    return VideoCounter(
        counter="tracks",
        tracker=tracker,
        line_y=video.get("line_y"),
        fps=fps,
        render=bool(video.get("write_video", True)),
    )


def run_track(cfg: DictConfig | dict, detect_override: Any = None) -> dict[str, Any]:
    """Run ``src/track.py``; returns the summary written to ``summary.json``.

    ``detect_override(frame_bgr, frame_number)`` replaces the configured detector (tests).
    """
    if not isinstance(cfg, DictConfig):
        cfg = OmegaConf.create(dict(cfg))
    if OmegaConf.is_missing(cfg, "input") or not cfg.get("input"):
        raise ConfigError(
            "input is required: python src/track.py ckpt=model.ckpt input=PATH (a video, a "
            "folder of frames, a MOTChallenge sequence or a folder of sequences)."
        )
    kind = cfg.get("detections", "model")
    if kind not in DETECTIONS:
        raise ConfigError(f"detections={kind!r} is not known; choose one of {DETECTIONS}.")
    tracker_cfg = _plain(cfg.get("tracker")) or {"name": "dotloc"}
    stitch = stitch_options(tracker_cfg)
    build_tracker(tracker_cfg)  # fail on a bad tracker config before any frame is read
    sequences = open_sequences(str(cfg.input))
    out = _output_dir(cfg)
    (out / "tracks").mkdir(parents=True, exist_ok=True)
    detect, info = (detect_override, {"kind": "custom"}) if detect_override else (None, {})
    if detect is None and kind == "model":
        detect, info = _model_detector(cfg)
    write_outputs = bool((_plain(cfg.get("video")) or {}).get("outputs", True))
    summary: dict[str, Any] = {
        "input": str(cfg.input),
        "detections": info if kind == "model" else {"kind": "simulated", **_plain(cfg.simulate)},
        "tracker": tracker_cfg,
        "sequences": {},
    }
    results: list[tuple[TrackSet, TrackSet | None]] = []
    for seq in sequences:
        tracker = build_tracker(tracker_cfg)
        scale = _scale(cfg, seq)
        if scale is not None and hasattr(tracker, "px_per_m"):
            tracker.px_per_m = scale
        seq_detect = detect if detect is not None else _simulated_detector(cfg, seq)
        fps = float(seq.fps or 30.0)
        counter = _counter(cfg, tracker, fps) if write_outputs else None
        run = track_sequence(
            seq.frames(),
            seq_detect,
            tracker,
            counter,
            out / seq.name if write_outputs else None,
            write_video=bool((_plain(cfg.get("video")) or {}).get("write_video", True)),
            max_frames=cfg.get("max_frames"),
        )
        n_raw = len(np.unique(run.rows[:, 1])) if len(run.rows) else 0
        rows = run.log.tracks(stitch, scale)
        length = seq.length if seq.length is not None else run.n_frames
        if cfg.get("max_frames"):
            length = min(length, int(cfg.max_frames))
        tracks = TrackSet(seq.name, max(length, 1), rows)
        write_tracker_file(out / "tracks" / f"{seq.name}.txt", tracks)
        gt = seq.gt
        if gt is not None and length < gt.length:
            gt = TrackSet(gt.name, length, gt.rows[gt.rows[:, 0] <= length])
        results.append((tracks, gt))
        n = max(run.n_frames, 1)
        summary["sequences"][seq.name] = {
            "n_frames": run.n_frames,
            "n_track_ids": n_raw,
            "n_people": tracks.n_ids,
            "detect_ms_per_frame": round(1000 * run.detect_s / n, 3),
            "track_ms_per_frame": round(1000 * run.track_s / n, 3),
            "px_per_m": scale,
            "motion_failures": int(getattr(tracker, "motion_failures", 0)),
        }
        log.info("%s: %d frames, %d people", seq.name, run.n_frames, tracks.n_ids)
    summary["n_people"] = int(sum(v["n_people"] for v in summary["sequences"].values()))
    if bool(cfg.get("evaluate", True)) and results and all(g is not None for _, g in results):
        eval_cfg = _plain(cfg.get("evaluation")) or {}
        report = evaluate_tracks(
            [g for _, g in results],
            [t for t, _ in results],
            threshold=float(eval_cfg.get("threshold", 0.5)),
        )
        write_report(report, out)
        summary["metrics"] = {
            k: (None if isinstance(v, float) and not np.isfinite(v) else v)
            for k, v in report.metrics.items()
        }
    elif bool(cfg.get("evaluate", True)) and any(g is not None for _, g in results):
        raise DataError("some input sequences have gt/gt.txt and some not: evaluate=false.")
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    summary["out"] = str(out)
    return summary
