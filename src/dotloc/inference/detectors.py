"""Detectors: what turns a batch of frames into points, for ``src/predict.py``.

A *detector* is any callable ``detector(images) -> list of (N, 3) arrays``: ``images`` a list
of H x W x 3 uint8 RGB frames (sizes may differ), each result the frame's points as x, y,
confidence in that frame's own pixels. Three are built here:

* :class:`ModelDetector`: a Dot network (a checkpoint, or an exported ONNX file through
  :class:`~dotloc.inference.onnx_runtime.OnnxDotModel`) run by
  :func:`~dotloc.inference.predict_points` with fixed options (strategy, tiles, threshold,
  input size, batch size, half precision);
* :class:`PerImageDetector`: a per-image function such as the training-free
  :class:`~dotloc.baselines.blob.BlobDetector`;
* anything else with that signature, e.g. an oracle returning known positions in tests.

:func:`build_detector` makes the first two from ``src/predict.py``'s options.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import torch

from dotloc.errors import ConfigError
from dotloc.inference.options import (
    extraction_options,
    refuse_extraction_options,
    resolve_device,
)
from dotloc.inference.predict_points import predict_points
from dotloc.neighbour_support import DEFAULT_SUPPORT_RADIUS
from dotloc.option_types import size_pair, tile_counts

DEFAULT_THRESHOLD = 0.2
BASELINES = ("blob",)


class Detector(Protocol):
    """``detector(images)``: per RGB uint8 frame, an (N, 3) array of x, y, confidence."""

    def __call__(self, images: Sequence[np.ndarray]) -> list[np.ndarray]: ...


class ModelDetector:
    """A Dot network with fixed :func:`~dotloc.inference.predict_points` options.

    ``batch_size`` is the number of model inputs (frames, or tiles with ``sliding_window``)
    per forward pass; consecutive inputs of one size are batched, so frames of different sizes
    are fine. ``half=None`` uses fp16 autocast for a PyTorch model on CUDA.
    """

    def __init__(
        self,
        model: Any,
        strategy: str = "full",
        tiles: int | Sequence[int] = (4, 4),
        overlap: float = 0,
        threshold: float = DEFAULT_THRESHOLD,
        kernel: int = 3,
        offset: float | str = 0.0,
        refine: str | None = None,
        input_size: Sequence[int] | None = None,
        batch_size: int = 4,
        half: bool | None = None,
        isolated_threshold: float | None = None,
        support_radius: float = DEFAULT_SUPPORT_RADIUS,
    ) -> None:
        self.model = model
        self.options: dict[str, Any] = {
            "strategy": strategy,
            "tiles": tiles,
            "overlap": overlap,
            "threshold": float(threshold),
            "kernel": int(kernel),
            "offset": offset,
            "refine": refine,
            "input_size": None if input_size is None else tuple(int(v) for v in input_size),
            "batch_size": int(batch_size),
            "half": half,
            "isolated_threshold": None if isolated_threshold is None else float(isolated_threshold),
            "support_radius": float(support_radius),
        }

    def __call__(self, images: Sequence[np.ndarray]) -> list[np.ndarray]:
        """Points of each frame, in its own pixels (see :func:`predict_points`)."""
        if not len(images):
            return []
        return predict_points(self.model, list(images), **self.options)


class PerImageDetector:
    """A detector from a function of one image, ``fn(image) -> (N, 3)`` (e.g. BlobDetector)."""

    def __init__(self, fn: Callable[[np.ndarray], np.ndarray]) -> None:
        self.fn = fn

    def __call__(self, images: Sequence[np.ndarray]) -> list[np.ndarray]:
        """``fn`` applied to each frame, as float32 (N, 3) arrays."""
        return [np.asarray(self.fn(image), dtype=np.float32).reshape(-1, 3) for image in images]


def build_detector(
    ckpt: str | Path | None = None,
    onnx: str | Path | None = None,
    baseline: str | None = None,
    blob: Mapping[str, Any] | None = None,
    device: str = "auto",
    strategy: str = "full",
    tiles: Any = (4, 4),
    overlap: float = 0,
    threshold: float | None = None,
    kernel: int | None = None,
    offset: float | str | None = None,
    refine: str | None = None,
    input_size: Sequence[int] | None = None,
    batch_size: int = 4,
    half: bool | None = None,
    isolated_threshold: float | str | None = None,
    support_radius: float | None = None,
) -> tuple[Detector, dict[str, Any]]:
    """The detector ``src/predict.py`` runs, and a description of it for the run's summary.

    Exactly one of ``ckpt`` (a dotloc checkpoint), ``onnx`` (an exported ``.onnx`` file) or
    ``baseline="blob"`` (with ``blob`` = BlobDetector options) is required. ``threshold``,
    ``kernel``, ``offset`` and ``refine`` default to the checkpoint's own extraction settings
    (from training), else threshold 0.2, kernel 3, offset 0, no refinement; likewise
    ``isolated_threshold`` and ``support_radius`` (neighbour support, else off). An ONNX graph
    exported at a fixed size gets that size as ``input_size`` unless one is given (every
    input is resized to it and its points scaled back). ``device="auto"`` is CUDA when
    available, and ``half=None`` then runs a checkpoint in fp16 autocast.
    """
    given = [name for name, v in (("ckpt", ckpt), ("onnx", onnx), ("baseline", baseline)) if v]
    if len(given) != 1:
        raise ConfigError(
            "Give exactly one of ckpt=PATH (a dotloc checkpoint), onnx=PATH (an exported .onnx "
            f"file) or baseline=blob (training-free); got {', '.join(given) or 'none'}."
        )
    tiles = None if tiles is None else tile_counts(tiles)
    input_size = size_pair(input_size, "input_size")
    if not isinstance(batch_size, int) or isinstance(batch_size, bool) or batch_size < 1:
        raise ConfigError(f"batch_size must be a positive int; got {batch_size!r}.")
    chosen = {
        "threshold": threshold, "kernel": kernel, "offset": offset, "refine": refine,
        "isolated_threshold": isolated_threshold, "support_radius": support_radius,
    }
    if baseline is not None:
        refuse_extraction_options(
            chosen, f"baseline={baseline}", "its options are blob.sigma, blob.threshold (the "
            "minimum DoG response) and blob.polarity."
        )
        return _blob_detector(baseline, blob or {}, strategy)
    extraction_options(None, **chosen)  # a bad value fails before any model is loaded

    resolved = resolve_device(device)
    hparams: dict[str, Any] = {}
    if ckpt:
        from dotloc.checkpoint import load_model  # the encoders (timm, smp): only for ckpt=

        model, hparams = load_model(Path(ckpt).expanduser())
        model = model.to(resolved).eval()
        info: dict[str, Any] = {"kind": "checkpoint", "path": str(ckpt), "model": model.config}
    else:
        model = _onnx_model(Path(onnx).expanduser(), resolved)
        info = {
            "kind": "onnx",
            "path": str(onnx),
            "model": model.metadata.get("model"),
            "providers": list(model.session.get_providers()),
        }
        if not model.session.get_providers()[0].startswith("CUDA"):
            resolved = torch.device("cpu")
        graph_h, graph_w = model.input_hw
        if input_size is None and graph_h is not None and graph_w is not None:
            # a graph of fixed size runs only at that size: resize every input to it
            input_size = (graph_w, graph_h)
            info["input_size_from"] = "the ONNX graph's fixed input size"
    options = extraction_options(hparams, **chosen, source=str(ckpt) if ckpt else None)
    detector = ModelDetector(
        model,
        strategy=strategy,
        tiles=tiles if tiles is not None else (4, 4),
        overlap=overlap,
        input_size=input_size,
        batch_size=batch_size,
        half=half,
        **options,
    )
    info.update(
        {
            "device": str(resolved),
            "half": bool(half) if half is not None else resolved.type == "cuda" and bool(ckpt),
            **{k: v for k, v in detector.options.items() if k != "half"},
        }
    )
    if detector.options["input_size"] is not None:
        info["input_size"] = list(detector.options["input_size"])
    return detector, info


def _onnx_model(path: Path, device: torch.device) -> Any:
    import onnxruntime as ort  # optional dependency (dotloc[onnx]): only for onnx=

    from dotloc.inference.onnx_runtime import OnnxDotModel  # needs onnxruntime too

    providers = ["CPUExecutionProvider"]
    if device.type == "cuda" and "CUDAExecutionProvider" in ort.get_available_providers():
        providers.insert(0, "CUDAExecutionProvider")
    return OnnxDotModel(path, providers=providers)


def _blob_detector(
    baseline: str, options: Mapping[str, Any], strategy: str
) -> tuple[Detector, dict[str, Any]]:
    from dotloc.baselines.blob import BlobDetector  # pulls in dotloc.evaluation: only for baseline=

    if baseline not in BASELINES:
        raise ConfigError(f"baseline={baseline!r} is not known; choose one of {BASELINES}.")
    if strategy != "full":
        raise ConfigError(
            f"strategy={strategy!r} does not apply to baseline=blob (a local filter over the "
            f"whole frame); leave strategy=full."
        )
    known = {"sigma", "threshold", "polarity", "channel", "ratio", "max_points"}
    unknown = sorted(set(options) - known)
    if unknown:
        raise ConfigError(f"Unknown blob option(s) {unknown}; known: {sorted(known)}.")
    threshold = options.get("threshold")
    if isinstance(threshold, (int, float)) and not isinstance(threshold, bool) and threshold >= 1:
        raise ConfigError(
            f"blob.threshold={threshold!r}: the DoG response of an image (grey levels / 255) "
            f"stays below 1, so nothing would be found; use a small value such as 0.02."
        )
    blob = BlobDetector(**{k: v for k, v in options.items() if v is not None})
    return PerImageDetector(blob), {"kind": "baseline", "baseline": baseline, **blob.params}
