"""Loading the authors' published checkpoints and converting them to dotloc checkpoints."""

from __future__ import annotations

import pytest
import torch

import dotloc
from dotloc.checkpoint import load_model
from dotloc.errors import CheckpointError
from dotloc.models.official import NORMALIZATION, load_official_checkpoint

from .official_layout import official_checkpoint, reference_forward


def pd_key_layout() -> set[str]:
    """Non-encoder, non-BN-statistics keys of the authors' PD model (from their checkpoints)."""
    keys = set()
    for b in range(4):
        p = f"pre.blocks.{b}."
        keys |= {p + k for k in ("conv.weight", "conv.bias", "bn.weight", "bn.bias")}
        keys |= {p + "attn." + k for k in ("conv1.weight", "conv1.bias", "bn1.weight", "bn1.bias",
                                            "conv_h.weight", "conv_h.bias", "conv_w.weight", "conv_w.bias")}
    keys |= {"pre.conv_1.weight", "pre.conv_1.bias", "pre.bn_1.weight", "pre.bn_1.bias", "pre.conv_2.weight", "pre.conv_2.bias"}
    for b in range(5):
        for c in (1, 2):
            keys |= {f"decoder.blocks.{b}.conv{c}.0.weight", f"decoder.blocks.{b}.conv{c}.1.weight", f"decoder.blocks.{b}.conv{c}.1.bias"}
    for h in range(3):  # heads 3 and 4 of the authors' model are unused and left out
        keys |= {f"segmentation_head.{h}.0.weight", f"segmentation_head.{h}.0.bias"}
    return keys


def test_key_layout_and_shapes_match_the_published_mit_b2_model() -> None:
    model = dotloc.build_model("mit_b2", stem="pd", factor=4)
    params = {k: tuple(v.shape) for k, v in model.named_parameters() if not k.startswith("encoder.")}
    assert set(params) == pd_key_layout()
    assert params["decoder.blocks.0.conv1.0.weight"] == (256, 832, 3, 3)
    assert params["decoder.blocks.3.conv1.0.weight"] == (32, 64, 3, 3)
    assert params["decoder.blocks.4.conv1.0.weight"] == (16, 32, 3, 3)
    assert params["pre.blocks.0.conv.weight"] == (16, 12, 3, 3)
    assert params["pre.blocks.0.attn.conv_h.weight"] == (16, 8, 1, 1)
    assert params["segmentation_head.0.0.weight"] == (1, 16, 3, 3)
    n_encoder = len([k for k in model.state_dict() if k.startswith("encoder.")])
    assert n_encoder == 332


@pytest.mark.parametrize(("mode", "factor"), [("pixel", 4), ("pixel", 2), ("interpolate", 2)])
def test_loaded_model_equals_the_authors_network(tmp_path, mode: str, factor: int) -> None:
    ckpt = official_checkpoint("mit_b0", mode, factor)
    path = tmp_path / "official.ckpt"
    torch.save(ckpt, path)
    model, hparams = load_official_checkpoint(path)
    assert hparams["spatial_mode"] == mode and model.factor == factor
    assert model.config["stem"] == ("pd" if mode == "pixel" else "interpolate")
    x = torch.randn(1, 3, 32 * factor, 64 * factor)
    state = {k[len("network."):]: v for k, v in ckpt["state_dict"].items()}
    with torch.no_grad():
        ours = model(x)[0]
        theirs = reference_forward(state, x, "mit_b0", mode, factor)
    assert ours.shape == (1, 1, 32, 64)
    torch.testing.assert_close(ours, theirs, rtol=1e-4, atol=1e-5)


def test_pickled_checkpoint_loads_through_the_allow_list_only_with_the_official_loader(
    tmp_path,
) -> None:
    import warnings

    from lightning.fabric.utilities.data import AttributeDict

    ckpt = official_checkpoint("mit_b0", "pixel", 2, loss="mse")
    ckpt["hyper_parameters"] = AttributeDict(ckpt["hyper_parameters"])  # fails weights_only alone
    path = tmp_path / "published.ckpt"
    torch.save(ckpt, path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # read through the allow-list: no full unpickling
        model, _hparams = load_official_checkpoint(path)
    assert model.readout == "mse"
    torch.testing.assert_close(model.mean, torch.tensor(NORMALIZATION["dronecrowd"]["mean"]))
    with pytest.raises(CheckpointError, match="convert.py"):
        load_model(path)


def test_convert_writes_a_safe_dotloc_checkpoint(tmp_path) -> None:
    from dotloc.models.official import convert_official_checkpoint

    ckpt = official_checkpoint("mit_b0", "pixel", 4)
    src = tmp_path / "official.ckpt"
    torch.save(ckpt, src)
    out = tmp_path / "converted.ckpt"
    convert_official_checkpoint(src, out, dataset="upcount")
    model, hparams = load_model(out)
    official, _ = load_official_checkpoint(src)  # small test image_size: guessed as dronecrowd
    assert hparams["model"]["stem"] == "pd" and hparams["model"]["factor"] == 4
    assert hparams["normalization"] == NORMALIZATION["upcount"]
    x = torch.randn(1, 3, 128, 256)
    with torch.no_grad():
        torch.testing.assert_close(model(x)[0], official(x)[0])
    torch.load(out, weights_only=True)  # loads without unpickling


def test_checkpoint_of_another_architecture_is_refused(tmp_path) -> None:
    ckpt = official_checkpoint("mit_b0", "pixel", 4)
    ckpt["hyper_parameters"]["encoder_name"] = "mit_b1"  # weights are mit_b0's
    path = tmp_path / "wrong.ckpt"
    torch.save(ckpt, path)
    with pytest.raises(CheckpointError, match="another architecture"):
        load_official_checkpoint(path)


def test_hyper_parameters_with_inconsistent_sizes_are_refused(tmp_path) -> None:
    ckpt = official_checkpoint("mit_b0", "pixel", 4)
    ckpt["hyper_parameters"]["mask_size"] = (60, 32)
    path = tmp_path / "odd.ckpt"
    torch.save(ckpt, path)
    with pytest.raises(CheckpointError, match="not one integer multiple of mask_size 60x32"):
        load_official_checkpoint(path)
