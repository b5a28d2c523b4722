"""Helpers of the predict tests: image files, an oracle detector, a stand-in ONNX graph.

The stand-in network (``PeakModel``) and the dot helpers are the shared ones of tests/conftest.py.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np


def write_rgb(path: Path, image: np.ndarray) -> Path:
    """Write an RGB array losslessly (PNG) or as JPEG by suffix."""
    path.parent.mkdir(parents=True, exist_ok=True)
    assert cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    return path


class OracleDetector:
    """Returns a synthetic video's known head positions, frame after frame (``step`` apart)."""

    def __init__(self, video, step: int = 1) -> None:
        self.video = video
        self.step = step
        self.next_frame = 0
        self.calls: list[int] = []

    def __call__(self, images):
        self.calls.append(len(images))
        out = []
        for image in images:
            assert image.shape[:2] == self.video.frames[0].shape[:2]
            pts = self.video.points(self.next_frame)
            out.append(np.concatenate([pts, np.ones((len(pts), 1))], axis=1))
            self.next_frame += self.step
        return out


def truth_counts(video) -> dict[str, int]:
    """The video's scheduled crossings per direction, in the counters' names."""
    return {
        "down": sum(c.direction == 1 for c in video.crossings),
        "up": sum(c.direction == -1 for c in video.crossings),
    }


def write_bright_cell_onnx(path: Path, height: int, width: int, factor: int = 4) -> Path:
    """An ONNX graph doing what tests.conftest.PeakModel does, at a fixed input size, with dotloc metadata.

    Built node by node (no tracing), so it takes milliseconds.
    """
    import json

    import onnx
    from onnx import TensorProto, helper

    const = helper.make_tensor
    nodes = [
        helper.make_node("Slice", ["images", "starts", "ends", "axes"], ["first"]),
        helper.make_node(
            "MaxPool",
            ["first"],
            ["pooled"],
            kernel_shape=[factor, factor],
            strides=[factor, factor],
            ceil_mode=1,
        ),
        helper.make_node("Mul", ["pooled", "twenty"], ["scaled"]),
        helper.make_node("Sub", ["scaled", "ten"], ["logits"]),
    ]
    inits = [
        const("starts", TensorProto.INT64, [1], [0]),
        const("ends", TensorProto.INT64, [1], [1]),
        const("axes", TensorProto.INT64, [1], [1]),
        const("twenty", TensorProto.FLOAT, [], [20.0]),
        const("ten", TensorProto.FLOAT, [], [10.0]),
    ]
    mh, mw = -(-height // factor), -(-width // factor)
    graph = helper.make_graph(
        nodes,
        "bright_cells",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, ["batch", 3, height, width])],
        [helper.make_tensor_value_info("logits", TensorProto.FLOAT, ["batch", 1, mh, mw])],
        inits,
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    meta = {
        "dotloc.factor": factor,
        "dotloc.readout": "sigmoid",
        "dotloc.mean": [0.0, 0.0, 0.0],
        "dotloc.std": [1.0, 1.0, 1.0],
        "dotloc.input_size": [width, height],
        "dotloc.model": {"encoder": "bright_cells"},
    }
    for key, value in meta.items():
        entry = model.metadata_props.add()
        entry.key, entry.value = key, json.dumps(value)
    onnx.checker.check_model(model)
    onnx.save(model, str(path))
    return path
