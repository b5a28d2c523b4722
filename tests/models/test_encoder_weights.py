"""encoder_weights: null, a local file, or 'imagenet' (which fails fast and clearly offline)."""

from __future__ import annotations

import time

import pytest
import torch

import dotloc
from dotloc.errors import WeightsUnavailableError
from dotloc.models import encoders


@pytest.fixture
def offline(monkeypatch: pytest.MonkeyPatch, tmp_path):
    """No network and an empty Hugging Face cache."""
    monkeypatch.setenv("HF_HOME", str(tmp_path / "hf"))
    monkeypatch.setenv("HF_HUB_CACHE", str(tmp_path / "hf" / "hub"))
    from huggingface_hub import constants

    monkeypatch.setattr(constants, "HF_HUB_CACHE", str(tmp_path / "hf" / "hub"))
    monkeypatch.setattr(constants, "HF_HUB_OFFLINE", False)
    monkeypatch.setattr(encoders, "_hub_reachable", lambda timeout=3.0: False)


def test_imagenet_offline_fails_fast_with_advice(offline) -> None:
    start = time.perf_counter()
    with pytest.raises(WeightsUnavailableError) as info:
        dotloc.build_model("resnet18", stem="pd", factor=2, encoder_weights="imagenet")
    message = str(info.value)
    assert "encoder_weights=null" in message and "local file" in message
    assert "resnet18" in message
    # no network retries: the failure comes from the cache lookup, not from timeouts
    assert time.perf_counter() - start < 20


def test_timm_pretrained_offline_fails_with_advice(offline) -> None:
    with pytest.raises(WeightsUnavailableError, match="encoder_weights=null"):
        dotloc.build_model("tu-resnet10t", stem="pd", factor=2, encoder_weights="imagenet")


def test_unknown_pretrained_tag_lists_available() -> None:
    with pytest.raises(WeightsUnavailableError, match="available: imagenet"):
        dotloc.build_model("mit_b0", stem="pd", factor=2, encoder_weights="instagram")


def test_local_weights_file_is_loaded(tmp_path) -> None:
    source = dotloc.build_model("resnet18", stem="pd", factor=2)
    path = tmp_path / "encoder.pth"
    torch.save(source.encoder.state_dict(), path)
    model = dotloc.build_model("resnet18", stem="pd", factor=2, encoder_weights=str(path))
    for key, value in source.encoder.state_dict().items():
        assert torch.equal(model.encoder.state_dict()[key], value)


def test_local_weights_with_encoder_prefix_are_accepted(tmp_path) -> None:
    source = dotloc.build_model("resnet18", stem="pd", factor=2)
    path = tmp_path / "model.pt"
    torch.save({f"encoder.{k}": v for k, v in source.encoder.state_dict().items()}, path)
    model = dotloc.build_model("resnet18", stem="pd", factor=2, encoder_weights=str(path))
    key = "layer1.0.conv1.weight"
    assert torch.equal(model.encoder.state_dict()[key], source.encoder.state_dict()[key])


def test_local_weights_of_another_encoder_are_refused(tmp_path) -> None:
    path = tmp_path / "mit.pth"
    torch.save(dotloc.build_model("mit_b0", stem="pd", factor=2).encoder.state_dict(), path)
    with pytest.raises(WeightsUnavailableError, match="do not fit encoder 'resnet18'"):
        dotloc.build_model("resnet18", stem="pd", factor=2, encoder_weights=str(path))


def test_missing_weights_file_is_named(tmp_path) -> None:
    path = tmp_path / "nothing.pth"
    with pytest.raises(WeightsUnavailableError, match="nothing.pth"):
        dotloc.build_model("resnet18", stem="pd", factor=2, encoder_weights=str(path))
