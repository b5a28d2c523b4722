"""The evaluations behind ``src/eval.py``, callable from notebooks, tests and benchmarks.

- :func:`evaluate_checkpoint` / :func:`evaluate_model`: a Dot model on a split's images, run
  as :class:`~dotloc.eval.options.InferenceOptions` say;
- :func:`evaluate_predictions`: existing ``<stem>_loc.txt`` files of any method against the
  split's label files (no images needed);
- :func:`evaluate_blob`: the training-free blob detector, tuned on the validation split
  (:func:`~dotloc.baselines.tune_blob_detector`) and run on the evaluated split.

Each scores its frames as :class:`~dotloc.eval.options.ScoringOptions` say and returns
an :class:`~dotloc.evaluation.results.EvaluationResult`. ``data`` is the mapping of a
``conf/data/*.yaml`` node (:mod:`dotloc.eval.loading`). Points in original frame pixels
that land in the padding (x >= frame width or y >= frame height) are dropped and counted in
``info``; ground truth is scored as labelled (unclipped, as the toolkit scores it); frames are
identified by sequence name and frame number.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from dotloc.baselines.blob import BlobDetector, tune_blob_detector
from dotloc.checkpoint import load_model
from dotloc.errors import ConfigError, DataError
from dotloc.eval.loading import (
    batches,
    build_datamodule,
    frame_images,
    sample_frame,
    samples,
    split_loader,
    stage_of,
    to_frame_pixels,
)
from dotloc.eval.options import (
    BlobTuning,
    InferenceOptions,
    ScoringOptions,
    size_option,
)
from dotloc.evaluation.frames import Frame
from dotloc.evaluation.ground_truth import count_outside, split_ground_truth
from dotloc.evaluation.prediction_files import MISSING_POLICIES, load_frames
from dotloc.evaluation.results import EvaluationResult
from dotloc.inference.options import resolve_device
from dotloc.inference.predict_points import predict_points

log = logging.getLogger(__name__)


def _report_outside(frames: Sequence[Frame]) -> int:
    """Count (and log) GT points outside their frames: scored as labelled, like the toolkit."""
    n = sum(count_outside([f.gt], f.image_size) for f in frames if f.image_size is not None)
    if n:
        log.info(
            "%d GT point(s) lie outside their frame; they are scored as labelled (the toolkit "
            "does not clip them, the training loader does).",
            n,
        )
    return n


def _data_info(data: Mapping[str, Any], split: str) -> dict[str, Any]:
    info = {
        "dataset": data.get("dataset"),
        "root": str(data.get("root")),
        "split": split,
        "pad_mode": data.get("pad_mode", "pad"),
        "image_size": list(data["image_size"]) if data.get("image_size") is not None else None,
    }
    if data.get("test_styles"):
        info["test_styles"] = data["test_styles"]
    return info


# ---- a model on the images -----------------------------------------------------------------


def predict_frames(
    model: Any,
    loader: Any,
    inference: InferenceOptions | None = None,
    progress: bool = True,
) -> tuple[list[Frame], int]:
    """Run ``model`` over an evaluation loader; the frames (GT and predictions in original frame
    pixels) and the number of predicted points dropped because they lay in the padding."""
    kwargs = (inference or InferenceOptions()).predict_kwargs()
    frames: list[Frame] = []
    dropped = 0
    for batch in batches(loader, "eval", progress):
        points = predict_points(model, batch["image"], **kwargs)
        for sample in samples(batch):
            pred, n = to_frame_pixels(points[sample["i"]], sample["scale"], sample["size"])
            dropped += n
            frames.append(sample_frame(sample, pred))
    return frames, dropped


def evaluate_model(
    model: Any,
    data: Mapping[str, Any],
    split: str = "test",
    *,
    inference: InferenceOptions | None = None,
    scoring: ScoringOptions | None = None,
    progress: bool = True,
    info: Mapping[str, Any] | None = None,
) -> EvaluationResult:
    """Evaluate a model (in eval mode, on its device) on the ``split`` images of ``data``.

    The data module yields uint8 images padded / resized to ``data.image_size`` with masks at
    ``image_size / model.factor``; :func:`~dotloc.inference.predict_points` normalises them with
    the model's own mean / std on the model's device.

    Raises:
        ConfigError: ``data.image_size`` is not a multiple of the model's factor, or a bad option.
    """
    inference = inference or InferenceOptions()
    factor = int(getattr(model, "factor", 1))
    width, height = size_option(data.get("image_size"), "data.image_size") or (0, 0)
    if width % factor or height % factor or not width:
        fit = [math.ceil(width / factor) * factor, math.ceil(height / factor) * factor]
        raise ConfigError(
            f"data.image_size {width}x{height} is not a multiple of the model's factor {factor}; "
            f"set one, e.g. data.image_size=[{fit[0]},{fit[1]}]."
        )
    datamodule = build_datamodule(
        data,
        mask_size=[width // factor, height // factor],
        eval_batch_size=inference.batch_size,
        normalize_on_device=True,
    )
    loader = split_loader(datamodule, split)
    frames, dropped = predict_frames(model, loader, inference, progress)
    datamodule.teardown(stage_of(split))
    if dropped:
        log.info(
            "%d predicted point(s) lay in the padding beyond the frame and were dropped.", dropped
        )
    run_info = {
        "method": "dot",
        **_data_info(data, split),
        **inference.run_info(),
        "n_pred_in_padding": dropped,
        "n_gt_outside_frame": _report_outside(frames),
        **dict(info or {}),
    }
    return (scoring or ScoringOptions()).score(frames, run_info)


def evaluate_checkpoint(
    ckpt: str | os.PathLike, data: Mapping[str, Any], split: str = "test", *,
    device: str = "auto", **options: Any,
) -> EvaluationResult:
    """Evaluate a dotloc checkpoint (from training or ``src/convert.py``) on ``split`` of ``data``
    with :func:`evaluate_model`, on ``device`` (auto: CUDA when available).

    ``options``: :func:`evaluate_model`'s keywords (``inference``, ``scoring``, ``progress``,
    ``info``). Extraction options left None in ``inference`` come from the checkpoint.
    """
    inference = options.pop("inference", None) or InferenceOptions()
    model, hparams = load_model(ckpt)
    target = resolve_device(device)
    model = model.to(target).eval()
    run_info = {
        "label": Path(ckpt).stem,
        "ckpt": str(ckpt),
        "model": {k: model.config.get(k) for k in ("encoder", "stem", "factor", "readout")},
        "device": str(target),
        **dict(options.pop("info", None) or {}),
    }
    return evaluate_model(
        model,
        data,
        split,
        inference=inference.resolved(hparams, source=str(ckpt)),
        info=run_info,
        **options,
    )


# ---- prediction files ----------------------------------------------------------------------


def evaluate_predictions(
    pred_dir: str | os.PathLike,
    data: Mapping[str, Any],
    split: str = "test",
    *,
    missing: str = "error",
    scoring: ScoringOptions | None = None,
    info: Mapping[str, Any] | None = None,
) -> EvaluationResult:
    """Score the ``<stem>_loc.txt`` files in ``pred_dir`` against the label files of ``split``.

    Only ``data.dataset``, ``data.root``, ``data.fold`` and ``data.frame_size`` are used (the
    last for relative thresholds; GT outside it is counted, and scored as labelled). ``missing``:
    ``error`` (a labelled image without prediction file), ``empty`` (it counts as no
    detections, with a warning) or ``skip`` (it and its GT are left out, with a warning).
    """
    scoring = scoring or ScoringOptions()
    if missing not in MISSING_POLICIES:
        raise ConfigError(f"missing={missing!r}: choose one of {', '.join(MISSING_POLICIES)}.")
    pred_dir = Path(pred_dir).expanduser()
    if not pred_dir.is_dir():
        raise DataError(f"preds={pred_dir}: prediction directory not found.")
    frame_size = size_option(data.get("frame_size"), "data.frame_size")
    if scoring.relative and frame_size is None:
        raise ConfigError(
            "relative=true needs the frame size of the prediction files' images; set "
            "data.frame_size=[width,height]."
        )
    labels = split_ground_truth(
        str(data.get("dataset")), data["root"], split, data.get("fold"), frame_size
    )
    frames, report = load_frames(
        labels.points, pred_dir, missing=missing, parse_name=labels.parse, image_sizes=frame_size
    )
    if report.unexpected:
        log.warning(
            "%d prediction file(s) in %s belong to no labelled image of the %s split (e.g. "
            "%s_loc.txt); they are not scored. Is split=%s the split they were made for?",
            len(report.unexpected),
            pred_dir,
            split,
            report.unexpected[0],
            split,
        )
    run_info = {
        "method": "predictions",
        "label": pred_dir.name,
        "preds": str(pred_dir),
        "dataset": data.get("dataset"),
        "root": str(data.get("root")),
        "split": split,
        "missing": missing,
        "n_missing": report.n_missing,
        "missing_stems": report.missing[:20],
        "n_unexpected": len(report.unexpected),
        "n_gt_outside_frame": labels.n_outside,
        **dict(info or {}),
    }
    return scoring.score(frames, run_info)


# ---- the blob baseline ---------------------------------------------------------------------


def evaluate_blob(
    data: Mapping[str, Any],
    split: str = "test",
    *,
    blob: BlobTuning | Mapping[str, Any] | None = None,
    tune_split: str = "val",
    batch_size: int = 4,
    scoring: ScoringOptions | None = None,
    progress: bool = True,
    info: Mapping[str, Any] | None = None,
) -> EvaluationResult:
    """The training-free blob baseline: tuned on ``tune_split``, evaluated on ``split``.

    ``blob``: the tuning grid (:class:`~dotloc.eval.options.BlobTuning`, or the mapping of
    a ``blob:`` node). The detector sees each frame as the data module delivers it (padding cut
    off); its points are mapped to original frame pixels. The result's ``tuning`` is the grid's
    table.
    """
    grid = blob if isinstance(blob, BlobTuning) else BlobTuning.from_mapping(blob)
    scoring = scoring or ScoringOptions()
    if split == tune_split:
        log.warning("The blob detector is tuned and evaluated on the same split (%s).", split)
    image_size = size_option(data.get("image_size"), "data.image_size")
    datamodule = build_datamodule(  # no masks are made; mask_size only has to be consistent
        data,
        mask_size=list(image_size) if image_size else data.get("mask_size"),
        eval_batch_size=int(batch_size),
        normalize_on_device=True,
    )
    tune_loader = split_loader(datamodule, tune_split, grid.max_val_images)
    tuning_samples = (
        (image, sample["points"], sample["sequence"], sample["frame"])
        for batch in batches(tune_loader, f"tune blob ({tune_split})", progress)
        for sample, image in frame_images(batch)
    )
    n_tuning = len(tune_loader.dataset)
    detector, table = tune_blob_detector(tuning_samples, mode=scoring.mode, **grid.tuner_kwargs())
    log.info(
        "Blob detector tuned on %d %s image(s): %r; the same detector in predict: python "
        "src/predict.py baseline=blob blob.sigma=%g blob.threshold=%g blob.polarity=%s input=...",
        n_tuning,
        tune_split,
        detector,
        detector.sigma,
        detector.threshold,
        detector.polarity,
    )
    detector = BlobDetector(**detector.params)

    frames: list[Frame] = []
    for batch in batches(split_loader(datamodule, split), f"blob ({split})", progress):
        for sample, image in frame_images(batch):
            pred, _ = to_frame_pixels(detector(image), sample["scale"], sample["size"])
            frames.append(sample_frame(sample, pred))
    run_info = {
        "method": "blob",
        "label": "blob baseline",
        **_data_info(data, split),
        "detector": detector.params,
        "tuned_on": tune_split,
        "n_tuning_images": n_tuning,
        "n_gt_outside_frame": _report_outside(frames),
        **dict(info or {}),
    }
    result = scoring.score(frames, run_info)
    result.tuning = table
    return result
