"""read_image on hostile files: decompression bombs and EXIF orientation.

A file that declares more pixels than the limit is refused from its header, before anything is
decoded or allocated; photos with an EXIF orientation are turned upright, as viewers show them.
"""

from __future__ import annotations

import io
import struct
import time
import zlib
from pathlib import Path

import cv2
import numpy as np
import pytest
from PIL import Image, ImageOps

from dotloc.data.images import DEFAULT_MAX_PIXELS, MAX_PIXELS_ENV, read_image
from dotloc.errors import ConfigError, DataError
from dotloc.inference.predict_task import run_predict
from tests.predict_cli.configs import predict_config

ORIENTATION = 0x0112


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_bomb(width: int, height: int) -> bytes:
    """A PNG of a few hundred bytes that declares ``width`` x ``height`` RGB pixels."""
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    rows = zlib.compress(b"\0" * (1 + 3 * min(width, 1000)) * 8, 9)
    return (
        b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header) + _chunk(b"IDAT", rows) + _chunk(b"IEND", b"")
    )


def jpeg_bomb(width: int, height: int) -> bytes:
    """A small JPEG whose frame header (SOF0) is patched to declare ``width`` x ``height``."""
    ok, data = cv2.imencode(".jpg", np.zeros((8, 8, 3), np.uint8))
    assert ok
    data = bytearray(data.tobytes())
    sof = data.index(b"\xff\xc0")
    data[sof + 5 : sof + 9] = struct.pack(">HH", height, width)
    return bytes(data)


def bmp_bomb(width: int, height: int) -> bytes:
    ok, data = cv2.imencode(".bmp", np.zeros((2, 2, 3), np.uint8))
    assert ok
    data = bytearray(data.tobytes())
    data[18:26] = struct.pack("<ii", width, height)
    return bytes(data)


def tiff_bomb(width: int, height: int) -> bytes:
    """A 1 x 1 TIFF whose ImageWidth / ImageLength tags are patched."""
    buffer = io.BytesIO()
    Image.new("RGB", (1, 1)).save(buffer, format="TIFF")
    data = bytearray(buffer.getvalue())
    assert data[:2] == b"II"
    (ifd,) = struct.unpack_from("<I", data, 4)
    (count,) = struct.unpack_from("<H", data, ifd)
    for k in range(count):
        entry = ifd + 2 + 12 * k
        tag, kind = struct.unpack_from("<HH", data, entry)
        if tag in (256, 257):
            value = width if tag == 256 else height
            fmt = "<H" if kind == 3 else "<I"
            struct.pack_into(fmt, data, entry + 8, value)
    return bytes(data)


def webp_bomb(width: int, height: int, kind: str = "VP8X") -> bytes:
    """A 1 x 1 WebP whose first chunk (``VP8X``: extended, ``VP8L``: lossless, ``VP8 ``:
    lossy) is patched to declare ``width`` x ``height``."""
    buffer = io.BytesIO()
    options = {"VP8X": {"exif": b"Exif\x00\x00II*\x00\x08\x00\x00\x00\x00\x00"},
               "VP8L": {"lossless": True}, "VP8 ": {}}[kind]
    Image.new("RGB", (1, 1)).save(buffer, format="WEBP", **options)
    data = bytearray(buffer.getvalue())
    assert data[12:16] == kind.encode()
    if kind == "VP8X":
        data[24:27] = (width - 1).to_bytes(3, "little")
        data[27:30] = (height - 1).to_bytes(3, "little")
    elif kind == "VP8L":
        bits = int.from_bytes(data[21:25], "little") & ~((1 << 28) - 1)
        data[21:25] = (bits | (width - 1) | (height - 1) << 14).to_bytes(4, "little")
    else:
        struct.pack_into("<HH", data, 26, width, height)
    return bytes(data)


BOMBS = {"png": png_bomb, "jpg": jpeg_bomb, "bmp": bmp_bomb, "tif": tiff_bomb, "webp": webp_bomb}


@pytest.mark.parametrize(
    ("name", "data", "declared"),
    [
        ("lossy.webp", lambda: webp_bomb(16000, 12000, "VP8 "), "16000x12000"),
        ("lossless.webp", lambda: webp_bomb(16000, 12000, "VP8L"), "16000x12000"),
        ("huge.webp", lambda: webp_bomb(90000, 90000), "90000x90000"),
        ("huge.tif", lambda: tiff_bomb(90000, 90000), "90000x90000"),
    ],
)
def test_webp_and_tiff_bombs_are_refused_with_their_true_declared_size(
    tmp_path, name, data, declared
) -> None:
    """Beyond Pillow's own limit too: the size comes from the file's header, not Pillow."""
    path = tmp_path / name
    path.write_bytes(data())
    with pytest.raises(DataError, match=rf"declares {declared} pixels"):
        read_image(path)


@pytest.mark.parametrize("fmt", sorted(BOMBS))
def test_a_decompression_bomb_is_refused_from_its_header(tmp_path, fmt) -> None:
    path = tmp_path / f"bomb.{fmt}"
    path.write_bytes(BOMBS[fmt](20000, 20000))
    assert path.stat().st_size < 2000
    start = time.perf_counter()
    with pytest.raises(DataError) as info:
        read_image(path)
    assert time.perf_counter() - start < 1.0  # nothing of 400 megapixels was decoded
    message = str(info.value)
    assert str(path) in message and "20000x20000" in message
    assert f"{DEFAULT_MAX_PIXELS:,}" in message and MAX_PIXELS_ENV in message


def test_the_pixel_limit_is_configurable(tmp_path, monkeypatch) -> None:
    path = tmp_path / "frame.png"
    cv2.imwrite(str(path), np.zeros((48, 64, 3), np.uint8))
    assert read_image(path).shape == (48, 64, 3)
    with pytest.raises(DataError, match=r"64x48 .*3,072.*limit of 3,000"):
        read_image(path, max_pixels=3000)
    assert read_image(path, max_pixels=3072).shape == (48, 64, 3)
    monkeypatch.setenv(MAX_PIXELS_ENV, "3000")
    with pytest.raises(DataError, match=MAX_PIXELS_ENV):
        read_image(path)
    monkeypatch.setenv(MAX_PIXELS_ENV, "lots")
    with pytest.raises(ConfigError, match=rf"{MAX_PIXELS_ENV}='lots'"):
        read_image(path)
    with pytest.raises(ConfigError, match=r"max_pixels=0"):
        read_image(path, max_pixels=0)


def test_predict_takes_the_limit_as_an_option(tmp_path) -> None:
    images = tmp_path / "in"
    images.mkdir()
    cv2.imwrite(str(images / "small.png"), np.zeros((16, 16, 3), np.uint8))
    (images / "bomb.png").write_bytes(png_bomb(20000, 20000))
    base = [f"input={images}", "baseline=blob", "progress=false"]
    with pytest.raises(DataError, match=r"bomb\.png.*max_pixels"):
        run_predict(predict_config(*base, f"out={tmp_path / 'o1'}"))
    summary = run_predict(predict_config(*base, f"out={tmp_path / 'o2'}", "skip_unreadable=true"))
    assert summary["n_images"] == 1 and list(summary["skipped"]) == ["bomb.png"]
    small = [f"input={images / 'small.png'}", *base[1:]]
    with pytest.raises(DataError, match=r"small\.png declares 16x16 pixels \(256\).*limit of 100"):
        run_predict(predict_config(*small, f"out={tmp_path / 'o3'}", "max_pixels=100"))
    with pytest.raises(ConfigError, match=r"max_pixels=-5"):
        run_predict(predict_config(*base, f"out={tmp_path / 'o4'}", "max_pixels=-5"))


# ---- EXIF orientation ----------------------------------------------------------------------


def with_orientation(image: np.ndarray, orientation: int, path: Path, **save) -> Path:
    exif = Image.Exif()
    exif[ORIENTATION] = orientation
    Image.fromarray(image).save(path, exif=exif, **save)
    return path


@pytest.mark.parametrize("orientation", range(1, 9))
def test_exif_orientation_is_applied_as_viewers_do(tmp_path, orientation) -> None:
    """Every orientation (1..8) as Pillow's exif_transpose turns the stored pixels."""
    rng = np.random.default_rng(orientation)
    stored = rng.integers(0, 256, (3, 5, 3), dtype=np.uint8)  # 5 wide, 3 high: not symmetric
    path = with_orientation(stored, orientation, tmp_path / "photo.png")
    upright = np.asarray(ImageOps.exif_transpose(Image.open(path)).convert("RGB"))
    got = read_image(path)
    np.testing.assert_array_equal(got, upright)
    assert got.shape == ((5, 3, 3) if orientation >= 5 else (3, 5, 3))


@pytest.mark.parametrize("decoder", ["simplejpeg", "opencv"])
def test_a_phone_jpeg_rotated_by_exif_comes_out_upright(tmp_path, decoder) -> None:
    stored = np.zeros((48, 64, 3), np.uint8)
    stored[4:12, 40:56] = 255  # a bright block near the top right of the stored grid
    path = with_orientation(stored, 6, tmp_path / "phone.jpg", quality=95)  # 6: rotate 90 CW
    got = read_image(path, decoder=decoder)
    assert got.shape == (64, 48, 3)
    np.testing.assert_allclose(got.astype(float), np.rot90(stored, -1).astype(float), atol=40)
    bright = np.argwhere(got[:, :, 0] > 128)
    assert bright[:, 0].min() >= 38 and bright[:, 1].min() >= 34  # now bottom right


def test_a_broken_exif_block_is_ignored_not_fatal(tmp_path) -> None:
    path = tmp_path / "odd.png"
    Image.fromarray(np.full((4, 6, 3), 7, np.uint8)).save(path, exif=b"Exif\x00\x00garbage")
    assert read_image(path).shape == (4, 6, 3)
