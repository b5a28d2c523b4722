"""ONNX export (dynamic batch, metadata) and the onnxruntime path: parity with PyTorch."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch
from omegaconf import OmegaConf

from dotloc.errors import CheckpointError, ConfigError, DataError
from dotloc.inference import OnnxDotModel, export_onnx, predict_points, read_metadata
from dotloc.inference.export_task import run_export
from dotloc.inference.onnx_export import training_size
from tests.conftest import sorted_xy

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def onnx_file(tmp_path_factory: pytest.TempPathFactory, tiny_model) -> Path:
    path = tmp_path_factory.mktemp("onnx") / "tiny.onnx"
    report = export_onnx(tiny_model, path, height=128, width=128)
    assert report.max_abs_diff is not None and report.max_abs_diff < 1e-4
    return path


def test_exported_graph_has_a_dynamic_batch_and_the_export_size(onnx_file: Path) -> None:
    graph = onnx.load(str(onnx_file)).graph
    (graph_input,) = graph.input
    dims = graph_input.type.tensor_type.shape.dim
    assert graph_input.name == "images"
    assert dims[0].dim_param == "batch" and [d.dim_value for d in dims[1:]] == [3, 128, 128]
    assert [o.name for o in graph.output] == ["logits"]


def test_onnxruntime_logits_match_pytorch_with_batch_two(onnx_file: Path, tiny_model) -> None:
    batch = torch.randn(2, 3, 128, 128)
    with torch.no_grad():
        expected = tiny_model(batch)[0].numpy()
    got = OnnxDotModel(onnx_file)(batch.numpy())
    assert got.shape == expected.shape == (2, 1, 32, 32)
    assert np.abs(got - expected).max() < 1e-4
    as_torch = OnnxDotModel(onnx_file)(batch)
    assert isinstance(as_torch, torch.Tensor) and torch.allclose(as_torch, torch.from_numpy(got))


def test_metadata_carries_what_inference_needs(onnx_file: Path, tiny_model) -> None:
    meta = read_metadata(onnx_file)
    assert meta["factor"] == 4 and meta["readout"] == "sigmoid"
    np.testing.assert_allclose(meta["mean"], tiny_model.mean.tolist())
    np.testing.assert_allclose(meta["std"], tiny_model.std.tolist())
    assert meta["input_size"] == [128, 128] and meta["model"]["encoder"] == "resnet18"
    model = OnnxDotModel(onnx_file)
    assert (model.factor, model.readout, model.input_hw) == (4, "sigmoid", (128, 128))


def test_onnx_predict_points_equals_pytorch(onnx_file: Path, tiny_model) -> None:
    rng = np.random.default_rng(0)
    frames = [rng.integers(0, 256, (128, 128, 3), dtype=np.uint8) for _ in range(3)]
    eager = predict_points(tiny_model, frames, batch_size=2)
    runtime = OnnxDotModel(onnx_file).predict_points(frames, batch_size=2)
    for a, b in zip(eager, runtime):
        assert len(a) == len(b) > 0
        np.testing.assert_array_equal(sorted_xy(a), sorted_xy(b))
        np.testing.assert_allclose(np.sort(a[:, 2]), np.sort(b[:, 2]), atol=1e-5)


def test_onnx_sliding_window_with_tiles_of_the_export_size(onnx_file: Path, tiny_model) -> None:
    frame = np.random.default_rng(1).integers(0, 256, (256, 256, 3), dtype=np.uint8)
    options = {"strategy": "sliding_window", "tiles": (2, 2), "batch_size": 4}
    (eager,) = predict_points(tiny_model, [frame], **options)
    (runtime,) = predict_points(OnnxDotModel(onnx_file), [frame], **options)
    assert len(eager) > 0
    np.testing.assert_array_equal(sorted_xy(eager), sorted_xy(runtime))


def test_inputs_of_another_size_are_refused(onnx_file: Path) -> None:
    with pytest.raises(DataError, match="Re-export with height=96 width=128"):
        OnnxDotModel(onnx_file)(np.zeros((1, 3, 96, 128), np.float32))


def test_all_heads_export(tmp_path: Path, tiny_model) -> None:
    report = export_onnx(tiny_model, tmp_path / "heads.onnx", height=64, width=128, all_heads=True)
    assert report.outputs == ("logits", "logits_1_2", "logits_1_4")
    outs = OnnxDotModel(report.path).run(np.zeros((3, 3, 64, 128), np.float32))
    assert [o.shape for o in outs] == [(3, 1, 16, 32)] * 3
    assert not tiny_model.training


def test_dynamic_height_and_width_is_refused_when_the_trace_is_size_bound(
    tmp_path: Path, tiny_model
) -> None:
    with pytest.raises(ConfigError, match="dynamic_hw=false"):
        export_onnx(tiny_model, tmp_path / "dyn.onnx", height=128, width=128, dynamic_hw=True)
    assert list(tmp_path.iterdir()) == []  # nothing written, no temporary file left


def test_foreign_or_missing_onnx_files_are_refused(tmp_path: Path) -> None:
    with pytest.raises(CheckpointError, match="does not exist"):
        OnnxDotModel(tmp_path / "none.onnx")
    plain = tmp_path / "plain.onnx"
    tensor = onnx.helper.make_tensor_value_info
    graph = onnx.helper.make_graph(
        [onnx.helper.make_node("Identity", ["x"], ["y"])],
        "plain",
        [tensor("x", onnx.TensorProto.FLOAT, [1])],
        [tensor("y", onnx.TensorProto.FLOAT, [1])],
    )
    onnx.save(onnx.helper.make_model(graph), str(plain))
    with pytest.raises(CheckpointError, match="no dotloc metadata"):
        OnnxDotModel(plain)


def test_training_size_is_read_from_hparams() -> None:
    assert training_size({"image_size": [3840, 2176]}) == (2176, 3840)
    assert training_size({"data": {"image_size": [192, 128]}}) == (128, 192)
    assert training_size({}) is None


def _export_config():
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(str(ROOT / "conf"), version_base="1.3"):
        return compose("export")


def test_cli_needs_a_checkpoint() -> None:
    with pytest.raises(ConfigError, match="ckpt is required"):
        run_export(_export_config())


def test_cli_out_and_size_overrides(tmp_path: Path, tiny_checkpoint: Path) -> None:
    cfg = OmegaConf.merge(
        _export_config(),
        {
            "ckpt": str(tiny_checkpoint),
            "out": str(tmp_path / "a" / "m.onnx"),
            "height": 64,
            "width": 96,
            "check": False,
        },
    )
    written = run_export(cfg)
    assert written == tmp_path / "a" / "m.onnx"
    assert OnnxDotModel(written).input_hw == (64, 96)


def test_export_command_writes_onnx_next_to_the_checkpoint(
    tiny_checkpoint: Path, tiny_model
) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    done = subprocess.run(
        [sys.executable, str(ROOT / "src" / "export.py"), f"ckpt={tiny_checkpoint}", "check=false"],
        capture_output=True,
        text=True,
        check=False,
        cwd=tiny_checkpoint.parent,
        env=env,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    out = tiny_checkpoint.with_suffix(".onnx")
    assert f"wrote {out}" in done.stdout + done.stderr
    model = OnnxDotModel(out)
    assert model.input_hw == (128, 192)  # the training size stored in the checkpoint
    batch = torch.randn(2, 3, 128, 192)
    with torch.no_grad():
        expected = tiny_model(batch)[0].numpy()
    assert np.abs(model(batch.numpy()) - expected).max() < 1e-4
    assert sorted(p.name for p in tiny_checkpoint.parent.iterdir()) == ["tiny.ckpt", "tiny.onnx"]
