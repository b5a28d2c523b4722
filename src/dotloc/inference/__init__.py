"""Inference: whole-frame and sliding-window prediction, ONNX export and onnxruntime."""

from dotloc.inference.onnx_export import ExportReport, export_onnx
from dotloc.inference.onnx_runtime import OnnxDotModel, read_metadata
from dotloc.inference.predict_points import STRATEGIES, predict_points
from dotloc.inference.sliding_window import Tile, merge_tile_points, tile_grid

__all__ = [
    "STRATEGIES",
    "ExportReport",
    "OnnxDotModel",
    "Tile",
    "export_onnx",
    "merge_tile_points",
    "predict_points",
    "read_metadata",
    "tile_grid",
]
