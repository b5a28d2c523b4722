"""Reading an image file into an H x W x 3 uint8 RGB array, or a DataError that names the file.

JPEG goes through simplejpeg (libjpeg-turbo, bundled in its wheel) when it is installed: it
decodes straight to RGB, about 20 % faster than OpenCV's decode plus colour conversion at 4K, and
in strict mode it refuses corrupt or truncated data that OpenCV decodes into grey blocks without
a word. Without simplejpeg, or for CMYK JPEGs, OpenCV decodes; every other format (PNG, BMP,
TIFF, WebP) always goes through OpenCV. Grayscale, gray+alpha, RGBA and 16-bit images are
converted to 8-bit RGB (alpha dropped, 16-bit values rounded to 8 bits). EXIF orientation is
ignored: labels refer to the stored pixel grid.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from dotloc.errors import DataError

try:  # optional fast path; see the module docstring
    import simplejpeg
except ImportError:  # pragma: no cover - depends on the environment
    simplejpeg = None

IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp")

_JPEG_START = b"\xff\xd8\xff"
_JPEG_END = b"\xff\xd9"
_PNG_START = b"\x89PNG\r\n\x1a\n"


def jpeg_decoder() -> str:
    """Name of the JPEG decoder :func:`read_image` uses: ``"simplejpeg"`` or ``"opencv"``."""
    return "simplejpeg" if simplejpeg is not None else "opencv"


def read_image(path: str | Path, decoder: str | None = None) -> np.ndarray:
    """Read an image file as an H x W x 3 uint8 RGB array.

    Args:
        path: the image file.
        decoder: ``"simplejpeg"`` or ``"opencv"`` for JPEG files; None picks the fastest installed.

    Raises:
        DataError: the file is missing, empty, truncated, corrupt, or not an image, naming it.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise DataError(f"image file not found: {path}") from None
    except OSError as error:
        raise DataError(f"cannot read image file {path}: {error}") from None
    if not data:
        raise DataError(
            f"image file {path} is empty (0 bytes): the copy is incomplete; copy or extract it "
            "again from the dataset archive"
        )
    if data.startswith(_JPEG_START):
        return _read_jpeg(data, path, decoder or jpeg_decoder())
    if data.startswith(_PNG_START) and b"IEND" not in data[-16:]:
        raise DataError(f"PNG file {path} is truncated (no IEND chunk): copy it again")
    return _to_rgb8(_cv2_decode(data, path), path)


def _read_jpeg(data: bytes, path: Path, decoder: str) -> np.ndarray:
    if decoder not in ("simplejpeg", "opencv"):
        raise DataError(f"unknown JPEG decoder {decoder!r}; use 'simplejpeg' or 'opencv'")
    if decoder == "simplejpeg" and simplejpeg is not None:
        try:
            colorspace = simplejpeg.decode_jpeg_header(data)[2]
            if colorspace not in ("CMYK", "YCCK"):
                return simplejpeg.decode_jpeg(data, colorspace="RGB", strict=True)
        except ValueError as error:
            raise DataError(f"corrupt or truncated JPEG file {path}: {error}") from None
    # OpenCV may fill a truncated stream with grey instead of failing: look for the end marker.
    if _JPEG_END not in data[-1024:]:
        raise DataError(f"JPEG file {path} is truncated (no end-of-image marker): copy it again")
    return _to_rgb8(_cv2_decode(data, path), path)


def _cv2_decode(data: bytes, path: Path) -> np.ndarray:
    flags = cv2.IMREAD_UNCHANGED | cv2.IMREAD_IGNORE_ORIENTATION
    image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), flags)
    if image is None or image.size == 0:
        raise DataError(
            f"cannot decode image file {path}: it is corrupt, truncated or not an image "
            f"({len(data)} bytes)"
        )
    return image


def _to_rgb8(image: np.ndarray, path: Path) -> np.ndarray:
    """OpenCV's decoded array (gray, gray+alpha, BGR, BGRA; 8 or 16 bit) as 8-bit RGB."""
    if image.dtype == np.uint16:
        image = ((image.astype(np.uint32) * 255 + 32767) // 65535).astype(np.uint8)
    elif image.dtype != np.uint8:
        raise DataError(
            f"image file {path} has {image.dtype} pixels; only 8- and 16-bit images are supported"
        )
    if image.ndim == 2:
        return cv2.cvtColor(image, cv2.COLOR_GRAY2RGB)
    channels = image.shape[2]
    if channels == 1:
        return cv2.cvtColor(image[:, :, 0], cv2.COLOR_GRAY2RGB)
    if channels == 2:  # gray + alpha
        return cv2.cvtColor(np.ascontiguousarray(image[:, :, 0]), cv2.COLOR_GRAY2RGB)
    if channels == 3:
        return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
    if channels == 4:
        return cv2.cvtColor(image, cv2.COLOR_BGRA2RGB)
    raise DataError(f"image file {path} has {channels} channels; expected 1 to 4")
