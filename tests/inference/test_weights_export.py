"""``src/export.py format=weights``: a small weights-only checkpoint that loads like the full one."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf

from dotloc.checkpoint import load_model, read_checkpoint
from dotloc.errors import ConfigError
from dotloc.inference.export_task import run_export

ROOT = Path(__file__).resolve().parents[2]


def _config(**values):
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(str(ROOT / "conf"), version_base="1.3"):
        return OmegaConf.merge(compose("export"), values)


def test_half_weights_hold_only_the_network_in_float16_and_predict_alike(
    tmp_path: Path, tiny_checkpoint: Path, tiny_model
) -> None:
    out = run_export(_config(ckpt=str(tiny_checkpoint), format="weights", half=True,
                             out=str(tmp_path / "m.fp16.ckpt")))
    saved = read_checkpoint(out)
    assert set(saved) == {"state_dict", "hyper_parameters"}
    assert all(k.startswith("network.") for k in saved["state_dict"])
    floats = [v for v in saved["state_dict"].values() if v.is_floating_point()]
    assert floats and all(v.dtype == torch.float16 for v in floats)
    full = read_checkpoint(tiny_checkpoint)
    assert saved["hyper_parameters"] == full["hyper_parameters"]
    model, _ = load_model(out)
    assert next(model.parameters()).dtype == torch.float32  # fp16 file, fp32 model
    batch = torch.randn(1, 3, 64, 64)
    with torch.no_grad():
        expected, got = tiny_model(batch)[0], model(batch)[0]
    assert (got - expected).abs().max() < 5e-2 * expected.abs().max()


def test_default_name_sits_beside_the_checkpoint_and_is_not_replaced(tiny_checkpoint: Path):
    out = run_export(_config(ckpt=str(tiny_checkpoint), format="weights"))
    assert out == tiny_checkpoint.with_name(tiny_checkpoint.stem + ".weights.ckpt")
    full = read_checkpoint(out)
    assert all(v.dtype != torch.float16 for v in full["state_dict"].values())
    with pytest.raises(ConfigError, match="exists; give out=<another file>, or add overwrite=true"):
        run_export(_config(ckpt=str(tiny_checkpoint), format="weights"))
    out.unlink()


def test_bad_format_and_half_for_onnx_are_refused(tiny_checkpoint: Path) -> None:
    with pytest.raises(ConfigError, match="format must be one of"):
        run_export(_config(ckpt=str(tiny_checkpoint), format="pt"))
    with pytest.raises(ConfigError, match="half=true is for format=weights"):
        run_export(_config(ckpt=str(tiny_checkpoint), half=True))


def test_threshold_is_stored_with_the_weights_and_used_by_the_detector(
    tmp_path: Path, tiny_checkpoint: Path
) -> None:
    from dotloc.inference.predict_task import detector_from_config

    out = run_export(_config(ckpt=str(tiny_checkpoint), format="weights", threshold=0.45,
                             out=str(tmp_path / "m.ckpt")))
    saved = read_checkpoint(out)["hyper_parameters"]["extraction"]
    full = read_checkpoint(tiny_checkpoint)["hyper_parameters"].get("extraction") or {}
    assert saved == {**full, "threshold": 0.45}
    _detector, info = detector_from_config({"ckpt": str(out), "device": "cpu"})
    assert info["threshold"] == pytest.approx(0.45)
    with pytest.raises(ConfigError, match="threshold= is stored with format=weights"):
        run_export(_config(ckpt=str(tiny_checkpoint), threshold=0.45))


def test_neighbour_support_is_stored_with_the_weights_and_applied_by_the_detector(
    tmp_path: Path, tiny_checkpoint: Path
) -> None:
    import numpy as np

    from dotloc.inference.predict_task import detector_from_config

    out = run_export(_config(ckpt=str(tiny_checkpoint), format="weights", threshold=0.2,
                             isolated_threshold=0.45, support_radius=16, out=str(tmp_path / "m.ckpt")))
    saved = read_checkpoint(out)["hyper_parameters"]["extraction"]
    assert (saved["threshold"], saved["isolated_threshold"], saved["support_radius"]) == (0.2, 0.45, 16.0)
    image = np.random.default_rng(0).integers(0, 255, (96, 128, 3), dtype=np.uint8)
    stored, info = detector_from_config({"ckpt": str(out), "device": "cpu"})
    assert (info["isolated_threshold"], info["support_radius"]) == (0.45, 16.0)
    off, off_info = detector_from_config({"ckpt": str(out), "device": "cpu", "isolated_threshold": "none"})
    assert off_info["isolated_threshold"] is None
    with_support, without = stored([image])[0], off([image])[0]
    assert 0 < len(with_support) < len(without)  # this seed: 20 of 28 points, 12 seeds
    # support only removes points: the weak ones with no confident point within 16 px
    kept = {tuple(p) for p in with_support.tolist()}
    assert kept <= {tuple(p) for p in without.tolist()}
    seeds = without[without[:, 2] >= 0.45]
    for x, y, s in without.tolist():
        near = len(seeds) and np.hypot(seeds[:, 0] - x, seeds[:, 1] - y).min() <= 16
        assert ((x, y, s) in kept) == bool(s >= 0.45 or near)
    with pytest.raises(ConfigError, match=r"isolated_threshold=0.1: .* between the threshold \(0.2\) and 1"):
        run_export(_config(ckpt=str(tiny_checkpoint), format="weights", threshold=0.2,
                           isolated_threshold=0.1, out=str(tmp_path / "bad.ckpt")))
    assert not (tmp_path / "bad.ckpt").exists()
    with pytest.raises(ConfigError, match="isolated_threshold= is stored with format=weights"):
        run_export(_config(ckpt=str(tiny_checkpoint), isolated_threshold=0.45))
