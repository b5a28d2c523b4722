"""Export a Dot network to ONNX, with what inference needs stored in the file.

The graph takes ``images`` (B, 3, H, W), normalised, with a dynamic batch, and returns the main
head's ``logits`` (B, 1, ceil(H/f), ceil(W/f)) (or every head with ``all_heads``). Its
``metadata_props`` hold the factor, readout, mean, std, input size and model config as JSON, so
:class:`~dotloc.inference.onnx_runtime.OnnxDotModel` needs no checkpoint.

The legacy (TorchScript-tracing) exporter is used: the network computes its padding, the Pixel
Distill split and the head resizing from the input size in Python, which tracing records as
constants of the export size. The batch stays dynamic; a graph with dynamic height and width
is only kept if it matches PyTorch at a second size (it does not for the current stems, so the
export refuses it rather than write a graph that is silently wrong at other sizes).
"""

from __future__ import annotations

import io
import json
import math
import os
import warnings
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import torch
from torch import nn

from dotloc.errors import ConfigError, DotlocError

INPUT_NAME = "images"
HEAD_NAMES = ("logits", "logits_1_2", "logits_1_4", "logits_1_8", "logits_1_16")
DEFAULT_SIZE = (384, 640)  # (height, width) when the checkpoint stores no training size
PARITY_TOLERANCE = 1e-4


class ExportReport(NamedTuple):
    """What :func:`export_onnx` wrote and how closely onnxruntime matched PyTorch."""

    path: Path
    height: int
    width: int
    outputs: tuple[str, ...]
    max_abs_diff: float | None


class _Heads(nn.Module):
    """The network with a tuple of head outputs (the main one, or all)."""

    def __init__(self, model: nn.Module, all_heads: bool) -> None:
        super().__init__()
        self.model = model
        self.all_heads = all_heads

    def forward(self, images: torch.Tensor) -> tuple[torch.Tensor, ...]:
        heads = self.model(images)
        return tuple(heads) if self.all_heads else (heads[0],)


def training_size(hparams: dict[str, Any]) -> tuple[int, int] | None:
    """(height, width) of the network input the checkpoint was trained at, if it says.

    Looks for ``image_size`` = (w, h) at the top level (the authors' checkpoints) or under
    ``data`` (dotloc training).
    """
    for source in (hparams, hparams.get("data") or {}):
        size = source.get("image_size") if isinstance(source, dict) else None
        if size is not None and len(size) == 2:
            return int(size[1]), int(size[0])
    return None


def onnx_metadata(
    model: nn.Module, height: int, width: int, outputs: tuple[str, ...]
) -> dict[str, str]:
    """The ``metadata_props`` stored in the exported file."""
    return {
        "dotloc.factor": json.dumps(int(model.factor)),
        "dotloc.readout": json.dumps(model.readout),
        "dotloc.mean": json.dumps([float(v) for v in model.mean.tolist()]),
        "dotloc.std": json.dumps([float(v) for v in model.std.tolist()]),
        "dotloc.input_size": json.dumps([int(width), int(height)]),
        "dotloc.outputs": json.dumps(list(outputs)),
        "dotloc.model": json.dumps(dict(model.config)),
    }


def _trace(
    wrapper: nn.Module,
    example: torch.Tensor,
    opset: int,
    outputs: tuple[str, ...],
    dynamic_hw: bool,
) -> bytes:
    """The serialised ONNX graph of ``wrapper`` traced on ``example``."""
    axes = {0: "batch", 2: "height", 3: "width"} if dynamic_hw else {0: "batch"}
    out_axes = {0: "batch", 2: "mask_height", 3: "mask_width"} if dynamic_hw else {0: "batch"}
    dynamic_axes = {INPUT_NAME: axes, **{name: out_axes for name in outputs}}
    with warnings.catch_warnings():
        # Expected: shape arithmetic traced as constants (hence the fixed height and width),
        # and the note that the legacy exporter is no longer the default.
        warnings.simplefilter("ignore", torch.jit.TracerWarning)
        warnings.filterwarnings("ignore", category=DeprecationWarning, module=r"torch\.onnx.*")
        warnings.filterwarnings("ignore", message=".*legacy TorchScript-based ONNX export.*")
        buffer = io.BytesIO()
        torch.onnx.export(
            wrapper,
            (example,),
            buffer,
            dynamo=False,
            opset_version=opset,
            input_names=[INPUT_NAME],
            output_names=list(outputs),
            dynamic_axes=dynamic_axes,
            do_constant_folding=True,
        )
    return buffer.getvalue()


def _max_diff(session: Any, model: nn.Module, batch: torch.Tensor, n_out: int) -> float:
    with torch.inference_mode():
        expected = [t.float().cpu().numpy() for t in model(batch)[:n_out]]
    got = session.run(None, {INPUT_NAME: batch.float().cpu().numpy()})
    diffs = []
    for e, g in zip(expected, got):
        if e.shape != g.shape:
            return float("inf")
        if not (np.isfinite(e).all() and np.isfinite(g).all()):
            return float("nan")  # NaN > tolerance is false: never let it pass as a difference
        diffs.append(float(np.abs(e - g).max()))
    return max(diffs)


def export_onnx(
    model: nn.Module,
    path: str | os.PathLike,
    height: int,
    width: int,
    opset: int = 17,
    all_heads: bool = False,
    dynamic_hw: bool = False,
    check: bool = True,
    tolerance: float = PARITY_TOLERANCE,
) -> ExportReport:
    """Write ``model`` (a DotNet, normalisation set) to ``path`` as ONNX, batch dynamic.

    Args:
        model: the network; it is exported in eval mode and left unchanged.
        path: the ``.onnx`` file to write.
        height, width: the input size the graph is traced at (and fixed to, unless
            ``dynamic_hw``).
        opset: ONNX opset version.
        all_heads: export every deep-supervision head, not only the main one.
        dynamic_hw: also make height and width dynamic; refused unless the graph matches
            PyTorch at a second size.
        check: run onnxruntime on a batch of two (and a second size with ``dynamic_hw``) and
            raise if the logits differ from PyTorch by more than ``tolerance`` (relative to the
            logits' magnitude when that exceeds 1).
    """
    import onnx

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if height < 1 or width < 1:
        raise ConfigError(f"height and width must be positive; got {height} x {width}.")
    if not isinstance(opset, int) or opset < 11:
        raise ConfigError(f"opset={opset!r} is too old for this network's operators; use 17.")
    was_training = model.training
    model.eval()
    n_out = len(model.segmentation_head) if all_heads else 1
    outputs = HEAD_NAMES[:n_out]
    device = next(model.parameters()).device
    wrapper = _Heads(model, all_heads).eval()
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        example = torch.randn(1, 3, height, width, device=device)
        proto = onnx.load_from_string(_trace(wrapper, example, opset, outputs, dynamic_hw))
        for key, value in onnx_metadata(model, height, width, outputs).items():
            entry = proto.metadata_props.add()
            entry.key, entry.value = key, value
        onnx.save(proto, str(tmp))
        diff = None
        if check or dynamic_hw:
            diff = _verify(tmp, path, model, height, width, n_out, dynamic_hw, tolerance, device)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
        model.train(was_training)
    return ExportReport(path, int(height), int(width), tuple(outputs), diff)


def _verify(
    tmp: Path,
    path: Path,
    model: nn.Module,
    height: int,
    width: int,
    n_out: int,
    dynamic_hw: bool,
    tolerance: float,
    device: torch.device,
) -> float:
    import onnxruntime as ort

    session = ort.InferenceSession(str(tmp), providers=["CPUExecutionProvider"])
    generator = torch.Generator().manual_seed(0)
    batch = torch.randn(2, 3, height, width, generator=generator).to(device)
    diff = _max_diff(session, model, batch, n_out)
    with torch.inference_mode():
        scale = max(1.0, float(model(batch)[0].abs().max()))
    if math.isnan(diff) or math.isnan(scale):
        raise DotlocError(
            f"The ONNX check for {path} failed: the outputs on a batch of two are not finite "
            "(NaN or inf) in PyTorch or onnxruntime, so the model cannot be checked and the file "
            "was not written. The checkpoint's weights have likely diverged; export an earlier "
            "checkpoint of the run."
        )
    if not diff <= tolerance * scale:
        raise DotlocError(
            f"The ONNX graph for {path} differs from PyTorch by {diff:.3g} on a batch of two "
            f"(tolerance {tolerance * scale:.3g}), so it was not written. Try another opset."
        )
    if dynamic_hw:
        m = int(model.multiple)
        other = torch.randn(1, 3, height + m // 2, width + m // 2, generator=generator).to(device)
        other_diff = _max_diff(session, model, other, n_out)
        if not other_diff <= tolerance * scale:
            raise ConfigError(
                f"dynamic_hw=true: the traced graph is only right at {height} x {width} (at "
                f"{height + m // 2} x {width + m // 2} it differs from PyTorch by {other_diff:.3g}), "
                f"because the network's padding and stem sizes are traced as constants. Export "
                f"with dynamic_hw=false at the size you will run (height=..., width=...); the "
                f"batch stays dynamic."
            )
        diff = max(diff, other_diff)
    return diff
