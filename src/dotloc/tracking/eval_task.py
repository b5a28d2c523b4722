"""``src/eval_tracks.py``: score tracker files against tracking ground truth (conf/eval_tracks.yaml)."""

from __future__ import annotations

import logging
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from dotloc.errors import ConfigError
from dotloc.tracking.evaluate import TrackingReport, evaluate_tracks, write_report
from dotloc.tracking.mot import read_tracker_root
from dotloc.tracking.sources import load_ground_truth

log = logging.getLogger("dotloc")

SUMMARY_KEYS = (
    "hota",
    "deta",
    "assa",
    "mota",
    "idf1",
    "idsw",
    "idsw_per_100_gt_ids",
    "t_map",
    "t_ap_10",
    "tr_mae",
    "tr_nmae",
    "video_rmse",
    "video_wrae",
    "video_miae",
    "video_moae",
    "false_ids",
    "split_ids",
    "lost_gt_ids",
    "n_sequences",
    "n_gt_ids",
    "n_pred_ids",
)


def run_eval_tracks(cfg: DictConfig) -> tuple[TrackingReport, dict[str, Path]]:
    """Read GT and tracks as ``cfg`` says, evaluate, write metrics.json + per_sequence.csv."""
    if cfg.get("tracks") is None:
        raise ConfigError("tracks= is required: a folder of <seq>.txt tracker files.")
    data = cfg.get("data")
    dataset = root = None
    if data is not None:
        dataset = data.get("dataset") if isinstance(data, DictConfig) else str(data)
        root = data.get("root") if isinstance(data, DictConfig) else None
    sequences = cfg.get("sequences")
    sequences = list(OmegaConf.to_container(sequences)) if sequences is not None else None
    gt = load_ground_truth(cfg.get("gt"), dataset, root, cfg.get("split"), sequences)
    tracks = read_tracker_root(cfg.tracks, gt, cfg.get("missing", "error"))
    tap = cfg.get("tap") or {}
    report = evaluate_tracks(
        gt,
        tracks,
        threshold=float(cfg.get("threshold", 0.5)),
        box_size=float(cfg.get("box_size", 20.0)),
        tap_thresholds=tuple(float(t) for t in tap.get("thresholds", (0.10, 0.15, 0.20))),
        tap_distance=float(tap.get("distance", 25.0)),
        tap_n_frames=tap.get("n_frames"),
    )
    out = Path(cfg.get("out") or cfg.paths.output_dir)
    paths = write_report(report, out)
    log.info("tracking metrics written to %s", out)
    return report, paths


def format_summary(report: TrackingReport) -> str:
    """A two-column text table of the headline metrics."""
    lines = []
    for key in SUMMARY_KEYS:
        value = report.metrics.get(key)
        text = f"{value:.4f}" if isinstance(value, float) else str(value)
        lines.append(f"{key:<22}{text}")
    return "\n".join(lines)
