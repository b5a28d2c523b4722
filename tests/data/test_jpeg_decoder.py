"""The JPEG decoder choice: auto, simplejpeg, opencv, nvjpeg (the CPU decodes without CUDA)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import torch

from dotloc.data import images
from dotloc.data.images import JPEG_DECODER_ENV, jpeg_decoder, read_image, use_jpeg_decoder
from dotloc.errors import ConfigError, DataError
from tests.data.trees import frame, write_jpeg


@pytest.fixture(autouse=True)
def no_choice(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(JPEG_DECODER_ENV, raising=False)
    monkeypatch.setattr(images, "_warned_nvjpeg", set())


def test_the_choice_comes_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    fastest = jpeg_decoder()
    assert fastest in ("simplejpeg", "opencv")
    assert use_jpeg_decoder("OpenCV") == "opencv" and jpeg_decoder() == "opencv"
    assert use_jpeg_decoder("auto") == fastest and use_jpeg_decoder(None) == fastest
    with pytest.raises(ConfigError, match="jpeg_decoder: got 'turbo'"):
        use_jpeg_decoder("turbo")
    monkeypatch.setenv(JPEG_DECODER_ENV, "fast")
    with pytest.raises(ConfigError, match=f"{JPEG_DECODER_ENV}='fast'"):
        jpeg_decoder()


@pytest.mark.skipif(torch.cuda.is_available(), reason="the CPU fallback, on a machine without CUDA")
def test_nvjpeg_without_cuda_decodes_on_the_cpu_after_one_warning(tmp_path: Path) -> None:
    path = write_jpeg(tmp_path / "a.jpg", frame(48, 32, seed=3))
    expected = read_image(path, decoder="simplejpeg")
    use_jpeg_decoder("nvjpeg")
    with pytest.warns(UserWarning, match="jpeg_decoder=nvjpeg: CUDA is not available; decoding on the CPU"):
        first = read_image(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the reason was given once
        second = read_image(path)
    assert np.array_equal(first, expected) and np.array_equal(second, expected)
    broken = tmp_path / "b.jpg"
    broken.write_bytes(path.read_bytes()[:200])
    with pytest.raises(DataError, match="b.jpg"):  # the CPU decoder names the bad file
        read_image(broken)


def test_eval_and_predict_accept_the_option() -> None:
    from dotloc.option_types import EVAL, PREDICT

    for specs in (EVAL, PREDICT):
        spec = specs["jpeg_decoder"]
        assert all(spec.accepts(v) for v in ("auto", "nvjpeg", "opencv", "simplejpeg"))
        assert not spec.accepts("gpu")
