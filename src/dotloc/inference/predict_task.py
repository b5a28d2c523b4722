"""``dotloc-predict`` / ``src/predict.py``'s task: from ``conf/predict.yaml`` to files and a summary.

:func:`run_predict` resolves the input (an image, a folder, a glob or a video), builds the
detector (a checkpoint, an ONNX file or the blob baseline), runs the library API
:func:`~dotloc.inference.predict_files.predict_images` or
:func:`~dotloc.inference.predict_files.predict_video`, writes ``summary.json`` into the output folder
and returns the summary. Bad input or options raise :class:`~dotloc.errors.DotlocError`
subclasses naming the path or option, which the script turns into a message and exit status 2.
"""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from dotloc.checkpoint_path import checkpoint_option
from dotloc.data.images import max_pixels_limit, use_jpeg_decoder
from dotloc.data.sources import InputSource, is_predict_output, resolve_input
from dotloc.errors import ConfigError
from dotloc.inference.detectors import Detector, build_detector
from dotloc.inference.predict_files import predict_images, predict_video
from dotloc.inference.writing import write_text, writing

log = logging.getLogger("dotloc.predict")

#: The numbers of the config's ``video`` node that go to VideoCounter as they are.
COUNTER_NUMBERS = ("paper_radius", "target_height_m", "minimap_size", "heatmap_cell_m", "heatmap_sigma_m")


def _plain(node: Any) -> Any:
    if OmegaConf.is_config(node):
        return OmegaConf.to_container(node, resolve=True)
    return node


def output_dir(cfg: DictConfig) -> Path:
    """``cfg.out``, else the Hydra run directory (``paths.output_dir``)."""
    if cfg.get("out"):
        return Path(str(cfg.out)).expanduser()
    try:
        return Path(str(cfg.paths.output_dir))
    except OmegaConfBaseException as err:  # outside a Hydra run ${hydra:...} does not resolve
        raise ConfigError("out is required outside a Hydra run: give out=FOLDER.") from err


def check_output_dir(out: Path, overwrite: bool = False) -> Path:
    """Check the output folder ``out`` before anything is read, loaded or written.

    ``out`` must be a folder or not exist yet. A folder holding the outputs of an earlier
    predict run (its ``counts.csv``) is refused, as its ``loc/`` and ``overlays/`` files would be
    mixed with this run's, unless ``overwrite`` (see :func:`prepare_output_dir`).

    Raises:
        ConfigError: ``out`` or a folder above it is a file, or it holds an earlier run.
    """
    if not isinstance(overwrite, bool):
        raise ConfigError(f"overwrite={overwrite!r}: give true or false.")
    for path in (out, *out.parents):
        if path.exists() and not path.is_dir():
            raise ConfigError(
                f"out={out}: {path} is a file, not a folder. Give out= a folder (it is created "
                f"if missing); the file is left as it is."
            )
    if is_predict_output(out) and not overwrite:
        raise ConfigError(
            f"out={out} already holds the outputs of a predict run (counts.csv, loc/, "
            f"overlays/, ...): this run's files would be mixed with them. Give out= a new "
            f"folder, or add overwrite=true to replace them."
        )
    return out


def prepare_output_dir(out: Path, overwrite: bool = False) -> Path:
    """Create ``out`` once everything else has been checked; with ``overwrite``, first remove
    an earlier run's per-image files (``loc/**/*_loc.txt``, ``overlays/**/*.jpg``), whose
    names this run may not reuse; its other files are rewritten."""
    check_output_dir(out, overwrite)
    if is_predict_output(out):
        removed = [p for p in (out / "loc").rglob("*_loc.txt") if p.is_file()]
        removed += [p for p in (out / "overlays").rglob("*.jpg") if p.is_file()]
        for path in removed:
            path.unlink()
        log.info("overwrite=true: removed %d file(s) of the earlier run in %s", len(removed), out)
    with writing(out):
        out.mkdir(parents=True, exist_ok=True)
    return out


#: The old inline ``video.tracker`` keys, now options of the ``tracker`` group (conf/tracker/).
OLD_TRACKER_KEYS = ("max_distance", "max_missed", "min_hits", "motion", "compensate")


def tracker_options(
    tracker: Mapping[str, Any] | None, video: Mapping[str, Any]
) -> tuple[dict[str, Any], list[str]]:
    """The ``tracker`` group's options (conf/tracker/, default ``dotloc``), with the values
    given under their old names ``video.tracker.<key>``; and notes saying so.

    Raises:
        ConfigError: ``video.tracker`` holds a key that was never one of its options.
    """
    options = dict(tracker or {"name": "dotloc"})
    old = {k: v for k, v in dict(video.get("tracker") or {}).items() if v is not None}
    unknown = sorted(set(old) - set(OLD_TRACKER_KEYS))
    if unknown:
        raise ConfigError(
            f"video.tracker.{unknown[0]} is not an option: the tracker is the tracker group now; "
            f"give tracker=dotloc|dotloc_plus|norfair and tracker.{unknown[0]}=... "
            "(conf/tracker/)."
        )
    options.update(old)
    notes = [f"video.tracker.{k} is tracker.{k} now (conf/tracker/); used as given" for k in old]
    return options, notes


def video_options(
    video: Mapping[str, Any], tracker: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """``{"options": keyword arguments of predict_video, "notes": [...], "stitch": ...}``.

    ``video`` is the config's ``video`` node as a mapping, ``tracker`` its ``tracker`` node
    (conf/tracker/; ``None``: ``tracker=dotloc``). Builds the tracker
    (:func:`~dotloc.tracking.trackers.build_tracker`, as ``src/track.py`` does) and its
    stitching (``"stitch"``, :class:`~dotloc.tracking.stitching.StitchOptions` or ``None``),
    and, when there is a pose source (a ``telemetry`` file or ``pose.altitude_m``), the camera
    (``camera_from_config``), the :class:`~dotloc.video.telemetry.Telemetry` or the fixed
    :class:`~dotloc.video.ground_mapping.CameraPose`.
    """
    # dotloc.video / dotloc.tracking (scipy, OpenCV) are only loaded for a video
    from dotloc.tracking.trackers import build_tracker, stitch_options
    from dotloc.video.camera import camera_from_config
    from dotloc.video.ground_mapping import CameraPose
    from dotloc.video.telemetry import read_telemetry

    video = dict(video)
    pose_cfg = dict(video.get("pose") or {})
    known_pose = {"altitude_m", "pitch_deg", "yaw_deg", "lat", "lon"}
    if set(pose_cfg) - known_pose:
        raise ConfigError(
            f"Unknown video.pose key(s) {sorted(set(pose_cfg) - known_pose)}; "
            f"known: {sorted(known_pose)}."
        )
    pitch = float(pose_cfg.get("pitch_deg", -90.0))
    yaw = float(pose_cfg.get("yaw_deg", 0.0))
    telemetry = pose = camera = None
    notes = []
    if video.get("telemetry"):
        telemetry = read_telemetry(Path(str(video["telemetry"])).expanduser(), pitch, yaw)
        if pose_cfg.get("altitude_m") is not None:
            notes.append("video.pose.altitude_m ignored: the telemetry file gives the altitude")
    elif pose_cfg.get("altitude_m") is not None:
        lat, lon = pose_cfg.get("lat"), pose_cfg.get("lon")
        if (lat is None) != (lon is None):
            raise ConfigError("video.pose needs both lat and lon, or neither.")
        pose = CameraPose(
            float(pose_cfg["altitude_m"]),
            pitch,
            yaw,
            math.nan if lat is None else float(lat),
            math.nan if lon is None else float(lon),
        )
    if telemetry is not None or pose is not None:
        camera = camera_from_config(video.get("camera") or {})
    counter = video.get("counter", "tracks")
    tracker_built = stitch = None
    if counter == "tracks":
        tracker_cfg, renamed = tracker_options(tracker, video)
        notes.extend(renamed)
        tracker_built = build_tracker(tracker_cfg)
        stitch = stitch_options(tracker_cfg)
    options = {
        "counter": counter,
        "line_y": video.get("line_y"),
        "every": video.get("every", 1),
        "max_frames": video.get("max_frames"),
        "write_video": bool(video.get("write_video", True)),
        "tracker": tracker_built,
        "camera": camera,
        "telemetry": telemetry,
        "pose": pose,
        "fps": video.get("fps"),
        "loc_txt": bool(video.get("loc_txt", False)),
    }
    # VideoCounter's own defaults where the config leaves a value out (or null)
    options.update({k: float(video[k]) for k in COUNTER_NUMBERS if video.get(k) is not None})
    return {"options": options, "notes": notes, "stitch": stitch}


def _write_tracks(
    result: Any, built: Mapping[str, Any], name: str, out: Path
) -> dict[str, Any] | None:
    """``tracks/<video stem>.txt``, the tracks file src/track.py writes for the same video
    (stitched when ``tracker.stitch.enabled``); ``None`` without a tracker."""
    from dotloc.tracking.mot import TrackSet, write_tracker_file  # videos only, as above

    log = None if result.result is None else result.result.track_log
    if log is None:
        return None
    tracker = built["options"]["tracker"]
    rows = log.tracks(built["stitch"], getattr(tracker, "px_per_m", None))
    tracks = TrackSet(name, max(log.n_frames, 1), rows)
    path = write_tracker_file(out / "tracks" / f"{name}.txt", tracks)
    n_raw = len(set(log.rows()[:, 1].tolist()))
    return {"path": path, "n_track_ids": n_raw, "n_people": tracks.n_ids}


def _paths(outputs: Mapping[str, Path]) -> dict[str, str]:
    return {k: str(v) for k, v in outputs.items()}


def detector_from_config(cfg: DictConfig | Mapping[str, Any]) -> tuple[Detector, dict[str, Any]]:
    """The detector a predict-style config names (``ckpt=``, ``onnx=`` or ``baseline=``, with
    its strategy and extraction options): used by src/predict.py and src/track.py."""
    return build_detector(
        ckpt=checkpoint_option(cfg),
        onnx=cfg.get("onnx"),
        baseline=cfg.get("baseline"),
        blob=_plain(cfg.get("blob")),
        device=str(cfg.get("device", "auto")),
        strategy=str(cfg.get("strategy", "full")),
        tiles=_plain(cfg.get("tiles", [4, 4])),
        overlap=cfg.get("overlap", 0),
        threshold=cfg.get("threshold"),
        kernel=cfg.get("kernel"),
        offset=cfg.get("offset"),
        refine=cfg.get("refine"),
        isolated_threshold=cfg.get("isolated_threshold"),
        support_radius=cfg.get("support_radius"),
        input_size=_plain(cfg.get("input_size")),
        batch_size=cfg.get("batch_size", 4),
        half=cfg.get("half"),
    )


def run_predict(cfg: DictConfig | Mapping[str, Any], detector: Detector | None = None) -> dict:
    """Run ``src/predict.py`` with ``cfg``; returns the summary also written to summary.json.

    ``detector`` replaces the one the config describes (``ckpt`` / ``onnx`` / ``baseline``),
    e.g. an oracle in tests.
    """
    if not isinstance(cfg, DictConfig):
        cfg = OmegaConf.create(dict(cfg))
    if OmegaConf.is_missing(cfg, "input") or cfg.get("input") in (None, ""):
        raise ConfigError(
            "input is required: python src/predict.py ckpt=model.ckpt input=PATH (an image, a "
            "folder, a glob such as 'frames/*.jpg', or a video)."
        )
    overwrite = cfg.get("overwrite", False)
    out = check_output_dir(output_dir(cfg), overwrite)
    max_pixels = max_pixels_limit(cfg.get("max_pixels"))
    use_jpeg_decoder(cfg.get("jpeg_decoder"))
    source: InputSource = resolve_input(str(cfg.input))
    info: dict[str, Any]
    if detector is None:
        detector, info = detector_from_config(cfg)
    else:
        info = {"kind": "custom", "detector": type(detector).__name__}
    built = {}
    if source.kind == "video":
        built = video_options(_plain(cfg.get("video")) or {}, _plain(cfg.get("tracker")))
    prepare_output_dir(out, overwrite)  # only now, all options and the input checked
    outputs = dict(_plain(cfg.get("outputs")) or {})
    progress = bool(cfg.get("progress", True))
    batch_size = cfg.get("batch_size", 4)
    summary: dict[str, Any] = {"input": source.source, "kind": source.kind, "detector": info}
    if source.kind == "images":
        result = predict_images(
            detector,
            source,
            out,
            batch_size=batch_size,
            workers=int(cfg.get("workers", 2)),
            csv_points=bool(outputs.get("csv", True)),
            json_points=bool(outputs.get("json", True)),
            loc_txt=bool(outputs.get("loc_txt", True)),
            overlays=bool(outputs.get("overlays", True)),
            skip_unreadable=bool(cfg.get("skip_unreadable", False)),
            progress=progress,
            max_pixels=max_pixels,
        )
        counts = list(result.counts.values())
        summary.update(
            {
                "n_images": result.n_images,
                "n_points": result.n_points,
                "mean_count": (sum(counts) / len(counts)) if counts else 0.0,
                "max_count": max(counts, default=0),
                "skipped": result.skipped,
                "seconds": round(result.seconds, 3),
                "outputs": _paths(result.outputs),
            }
        )
        log.info(
            "%d image(s), %d point(s), mean count %.1f; files in %s",
            result.n_images,
            result.n_points,
            summary["mean_count"],
            out,
        )
    else:
        result = predict_video(
            detector,
            source.files[0],
            out,
            batch_size=batch_size,
            csv_points=bool(outputs.get("csv", True)),
            json_points=bool(outputs.get("json", True)),
            progress=progress,
            **built["options"],
        )
        per_frame = list(result.frame_counts.values())
        tracks = _write_tracks(result, built, source.files[0].stem, out)
        summary.update(
            {
                "counter": built["options"]["counter"],
                "counts": result.counts,
                "total_crossings": None if result.counts is None else sum(result.counts.values()),
                "n_frames": result.n_frames,
                "every": result.every,
                "fps": result.fps,
                "line_y": result.line_y,
                "mapped": built["options"]["camera"] is not None,
                "mean_count": sum(per_frame) / len(per_frame),
                "max_count": max(per_frame),
                "seconds": round(result.seconds, 3),
                "notes": built["notes"] + result.notes,
                "outputs": _paths(result.outputs),
            }
        )
        if tracks is not None:
            summary["n_track_ids"], summary["n_people"] = tracks["n_track_ids"], tracks["n_people"]
            summary["outputs"]["tracks_txt"] = str(tracks["path"])
        if result.counts is not None:
            log.info(
                "%s: %d frame(s); crossings %s; files in %s",
                source.files[0].name,
                result.n_frames,
                ", ".join(f"{k} {v}" for k, v in result.counts.items()),
                out,
            )
        for note in summary["notes"]:
            log.info("note: %s", note)
    summary["outputs"]["summary_json"] = str(out / "summary.json")
    write_text(out / "summary.json", json.dumps(summary, indent=2, default=str) + "\n")
    return summary
