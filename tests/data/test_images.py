"""read_image: every supported format becomes 8-bit RGB; every broken file is a DataError naming it."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from dotloc.data.images import read_image
from dotloc.errors import DataError
from tests.data.trees import write_jpeg


@pytest.fixture
def rgb() -> np.ndarray:
    image = np.zeros((48, 64, 3), dtype=np.uint8)
    image[..., 0] = 200  # red
    image[10:20, 10:20] = (10, 220, 30)  # a green square
    return image


def write_png(path: Path, array: np.ndarray) -> Path:
    assert cv2.imwrite(str(path), array)
    return path


@pytest.mark.parametrize("decoder", ["simplejpeg", "opencv"])
def test_jpeg_is_rgb(tmp_path: Path, rgb: np.ndarray, decoder: str) -> None:
    if decoder == "simplejpeg":
        pytest.importorskip("simplejpeg")
    image = read_image(write_jpeg(tmp_path / "a.jpg", rgb), decoder=decoder)
    assert image.shape == (48, 64, 3) and image.dtype == np.uint8
    assert abs(int(image[40, 40, 0]) - 200) < 8 and image[40, 40, 2] < 10  # red stays in channel 0
    assert image[15, 15, 1] > 200


def test_png_rgb_gray_rgba_and_16_bit(tmp_path: Path, rgb: np.ndarray) -> None:
    bgr = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)
    np.testing.assert_array_equal(read_image(write_png(tmp_path / "rgb.png", bgr)), rgb)

    gray = read_image(write_png(tmp_path / "gray.png", rgb[..., 1]))
    assert gray.shape == (48, 64, 3)
    np.testing.assert_array_equal(gray[..., 0], rgb[..., 1])
    np.testing.assert_array_equal(gray[..., 2], rgb[..., 1])

    bgra = np.dstack([bgr, np.full((48, 64), 7, np.uint8)])
    np.testing.assert_array_equal(read_image(write_png(tmp_path / "rgba.png", bgra)), rgb)

    deep = bgr.astype(np.uint16) * 257  # 16-bit with the same 8-bit content
    deep[0, 0] = (65535, 32896, 128)  # 255, 128, 0 after rounding
    image = read_image(write_png(tmp_path / "deep.png", deep))
    assert image.dtype == np.uint8
    np.testing.assert_array_equal(image[1:], rgb[1:])
    assert image[0, 0].tolist() == [0, 128, 255]


def test_gray_jpeg_becomes_rgb(tmp_path: Path, rgb: np.ndarray) -> None:
    path = tmp_path / "g.jpg"
    cv2.imwrite(str(path), rgb[..., 1])
    image = read_image(path)
    assert image.shape == (48, 64, 3)
    assert np.array_equal(image[..., 0], image[..., 2])


def test_zero_byte_and_missing(tmp_path: Path) -> None:
    empty = tmp_path / "empty.jpg"
    empty.write_bytes(b"")
    with pytest.raises(DataError, match=r"empty.jpg.*0 bytes"):
        read_image(empty)
    with pytest.raises(DataError, match=r"not found.*nope.jpg"):
        read_image(tmp_path / "nope.jpg")
    (tmp_path / "frame.jpg").mkdir()
    with pytest.raises(DataError, match=r"image file .*frame.jpg is a folder, not a file"):
        read_image(tmp_path / "frame.jpg")


@pytest.mark.parametrize("decoder", ["simplejpeg", "opencv"])
def test_truncated_jpeg(tmp_path: Path, rgb: np.ndarray, decoder: str) -> None:
    data = write_jpeg(tmp_path / "full.jpg", rgb).read_bytes()
    cut = tmp_path / "cut.jpg"
    cut.write_bytes(data[: len(data) * 2 // 3])
    with pytest.raises(DataError, match=r"cut.jpg.*truncated|truncated.*cut.jpg"):
        read_image(cut, decoder=decoder)


def test_corrupt_jpeg(tmp_path: Path) -> None:
    pytest.importorskip("simplejpeg")
    rng = np.random.default_rng(0)
    data = bytearray(
        write_jpeg(tmp_path / "full.jpg", rng.integers(0, 255, (96, 128, 3), np.uint8)).read_bytes()
    )
    middle = len(data) // 2
    data[middle : middle + 300] = rng.integers(0, 256, 300, dtype=np.uint8).tobytes()
    bad = tmp_path / "bad.jpg"
    bad.write_bytes(bytes(data))
    with pytest.raises(DataError, match=r"corrupt.*bad.jpg"):
        read_image(bad)


def test_not_an_image_and_truncated_png(tmp_path: Path, rgb: np.ndarray) -> None:
    text = tmp_path / "notes.png"
    text.write_text("hello, not a picture")
    with pytest.raises(DataError, match=r"cannot decode.*notes.png"):
        read_image(text)
    data = write_png(tmp_path / "ok.png", rgb).read_bytes()
    cut = tmp_path / "cut.png"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(DataError, match=r"cut.png.*truncated"):
        read_image(cut)
