"""Inference with onnxruntime on a graph written by :func:`~dotloc.inference.export_onnx`.

:class:`OnnxDotModel` reads the factor, readout and normalisation from the file's metadata, so
no checkpoint is needed, and has the surface :func:`~dotloc.inference.predict_points` uses
(``factor``, ``readout``, ``normalize``, ``__call__``): the postprocessing is the same code as
for the PyTorch model.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from dotloc.errors import CheckpointError, DataError
from dotloc.inference.predict_points import predict_points

REQUIRED_KEYS = ("dotloc.factor", "dotloc.readout", "dotloc.mean", "dotloc.std")


def read_metadata(path: str | os.PathLike) -> dict[str, Any]:
    """The ``dotloc.*`` metadata of an exported ONNX file, JSON-decoded, prefix removed."""
    import onnx

    path = Path(path)
    if not path.is_file():
        raise CheckpointError(
            f"ONNX file {path} does not exist; write one with `python src/export.py ckpt=...`."
        )
    try:
        proto = onnx.load(str(path), load_external_data=False)
    except Exception as err:
        raise CheckpointError(f"Cannot read ONNX file {path}: {err}") from err
    props = {p.key: p.value for p in proto.metadata_props}
    missing = [k for k in REQUIRED_KEYS if k not in props]
    if missing:
        raise CheckpointError(
            f"{path} has no dotloc metadata ({', '.join(missing)} missing); it was not written by "
            f"dotloc's export. Re-export it with `python src/export.py ckpt=...`."
        )
    return {k[len("dotloc.") :]: json.loads(v) for k, v in props.items() if k.startswith("dotloc.")}


class OnnxDotModel:
    """An exported Dot network run by onnxruntime.

    Args:
        path: the ``.onnx`` file.
        providers: onnxruntime execution providers (default: CPU).
        threads: intra-op threads (``None``: onnxruntime's default).
    """

    def __init__(
        self,
        path: str | os.PathLike,
        providers: Sequence[str] = ("CPUExecutionProvider",),
        threads: int | None = None,
    ) -> None:
        import onnxruntime as ort

        self.path = Path(path)
        self.metadata = read_metadata(self.path)
        self.factor = int(self.metadata["factor"])
        self.readout = str(self.metadata["readout"])
        self.mean = torch.tensor(self.metadata["mean"], dtype=torch.float32)
        self.std = torch.tensor(self.metadata["std"], dtype=torch.float32)
        self.device = torch.device("cpu")
        options = ort.SessionOptions()
        if threads is not None:
            options.intra_op_num_threads = int(threads)
        self.session = ort.InferenceSession(str(self.path), options, providers=list(providers))
        graph_input = self.session.get_inputs()[0]
        self.input_name = graph_input.name
        self.output_names = [o.name for o in self.session.get_outputs()]
        _, _, h, w = graph_input.shape
        self.input_hw = (h if isinstance(h, int) else None, w if isinstance(w, int) else None)

    def normalize(self, images: torch.Tensor) -> torch.Tensor:
        """(B, 3, H, W) images in 0..255 (uint8) or 0..1 (float) to network input."""
        x = images.float()
        if images.dtype == torch.uint8:
            x = x / 255.0
        mean, std = self.mean.to(x.device), self.std.to(x.device)
        return (x - mean.view(1, -1, 1, 1)) / std.view(1, -1, 1, 1)

    def run(self, batch: np.ndarray) -> list[np.ndarray]:
        """Every output of the graph for a normalised float32 (B, 3, H, W) batch."""
        batch = np.ascontiguousarray(batch, dtype=np.float32)
        if batch.ndim != 4 or batch.shape[1] != 3:
            raise DataError(f"ONNX input must be (B, 3, H, W); got shape {batch.shape}.")
        fixed_h, fixed_w = self.input_hw
        if (fixed_h is not None and batch.shape[2] != fixed_h) or (
            fixed_w is not None and batch.shape[3] != fixed_w
        ):
            raise DataError(
                f"{self.path} was exported for {fixed_h} x {fixed_w} inputs (height x width); got "
                f"{batch.shape[2]} x {batch.shape[3]}. Re-export with height={batch.shape[2]} "
                f"width={batch.shape[3]}, or pass input_size=({fixed_w}, {fixed_h}) to "
                f"predict_points to resize each input."
            )
        return self.session.run(None, {self.input_name: batch})

    def __call__(self, batch: np.ndarray | torch.Tensor) -> np.ndarray | torch.Tensor:
        """Main-head logits (B, 1, h, w) of a normalised batch, numpy or torch as given."""
        if isinstance(batch, torch.Tensor):
            logits = self.run(batch.detach().float().cpu().numpy())[0]
            return torch.from_numpy(logits).to(batch.device)
        return self.run(batch)[0]

    def predict_points(self, images: Any, **options: Any) -> list[np.ndarray]:
        """:func:`dotloc.inference.predict_points` with this model."""
        return predict_points(self, images, **options)
