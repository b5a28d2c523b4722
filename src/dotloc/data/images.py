"""Reading an image file into an H x W x 3 uint8 RGB array, or a DataError that names the file.

JPEG goes through simplejpeg (libjpeg-turbo, bundled in its wheel) when it is installed: it
decodes straight to RGB, about 20 % faster than OpenCV's decode plus colour conversion at 4K, and
in strict mode it refuses corrupt or truncated data that OpenCV decodes into grey blocks without
a word. Without simplejpeg, or for CMYK JPEGs, OpenCV decodes; every other format (PNG, BMP,
TIFF, WebP) always goes through OpenCV. Grayscale, gray+alpha, RGBA and 16-bit images are
converted to 8-bit RGB (alpha dropped, 16-bit values rounded to 8 bits).

``jpeg_decoder=nvjpeg`` (src/predict.py, src/eval.py; ``$DOTLOC_JPEG_DECODER`` for every
reader) decodes JPEGs on a CUDA GPU with nvjpeg through torchvision and hands back the same
H x W x 3 array. Where it cannot (no CUDA; a loader worker process, which cannot use CUDA; a
file nvjpeg refuses) the CPU decodes, after one warning that says why.

Two things are read from the file's header before anything is decoded:

* its declared size: a file declaring more than the pixel limit (:data:`DEFAULT_MAX_PIXELS`,
  100 megapixels, twelve 4K frames; the ``max_pixels`` argument, or the environment variable
  ``DOTLOC_MAX_IMAGE_PIXELS`` for every reader, dataset loaders included) is refused with a
  :class:`~dotloc.errors.DataError`, so that a decompression bomb (a PNG of a few hundred bytes
  declaring 20000 x 20000 pixels) never allocates gigabytes;
* its EXIF orientation (JPEG, PNG, TIFF, WebP): the pixels are turned upright as photo viewers
  and annotation tools show them (a phone or drone photo taken in portrait comes out in
  portrait), so points and labels refer to the upright image. A missing or unreadable EXIF
  block means orientation 1 (as stored).
"""

from __future__ import annotations

import io
import os
import struct
import warnings
from pathlib import Path

import cv2
import numpy as np

from dotloc.errors import ConfigError, DataError
from dotloc.user_files import read_user_bytes

try:  # optional fast path; see the module docstring
    import simplejpeg
except ImportError:  # pragma: no cover - depends on the environment
    simplejpeg = None

IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp")

_JPEG_START = b"\xff\xd8\xff"
_JPEG_END = b"\xff\xd9"
_PNG_START = b"\x89PNG\r\n\x1a\n"

#: Images may declare at most this many pixels (width x height) unless told otherwise.
DEFAULT_MAX_PIXELS = 100_000_000
#: The environment variable that sets the pixel limit of every :func:`read_image` call.
MAX_PIXELS_ENV = "DOTLOC_MAX_IMAGE_PIXELS"
_ORIENTATION_TAG = 0x0112
# JPEG start-of-frame markers (baseline, progressive, lossless, arithmetic): they hold the size
_JPEG_SOF = {0xC0, 0xC1, 0xC2, 0xC3, 0xC5, 0xC6, 0xC7, 0xC9, 0xCA, 0xCB, 0xCD, 0xCE, 0xCF}


#: JPEG decoders: two on the CPU, and nvjpeg on a CUDA GPU (through torchvision).
JPEG_DECODERS = ("simplejpeg", "opencv", "nvjpeg")
#: The environment variable that picks the JPEG decoder of every :func:`read_image` call.
JPEG_DECODER_ENV = "DOTLOC_JPEG_DECODER"
_warned_nvjpeg: set[str] = set()


def jpeg_decoder() -> str:
    """Name of the JPEG decoder :func:`read_image` uses by default: ``$DOTLOC_JPEG_DECODER``
    when set (``auto`` or one of :data:`JPEG_DECODERS`), else the fastest CPU decoder installed
    (``"simplejpeg"``, or ``"opencv"``).

    Raises:
        ConfigError: the variable names no decoder.
    """
    chosen = os.environ.get(JPEG_DECODER_ENV, "").strip().lower()
    if chosen and chosen != "auto":
        if chosen not in JPEG_DECODERS:
            raise ConfigError(
                f"{JPEG_DECODER_ENV}={chosen!r}: choose auto or one of {list(JPEG_DECODERS)} "
                f"(jpeg_decoder=... in src/predict.py and src/eval.py sets it)"
            )
        return chosen
    return "simplejpeg" if simplejpeg is not None else "opencv"


def use_jpeg_decoder(name: str | None) -> str:
    """Make ``name`` (``auto``, None or one of :data:`JPEG_DECODERS`) the decoder of this
    process and of the loader workers it starts; returns the decoder in use.

    Raises:
        ConfigError: an unknown name, naming the ``jpeg_decoder`` option.
    """
    value = "auto" if name is None else str(name).strip().lower()
    if value != "auto" and value not in JPEG_DECODERS:
        raise ConfigError(
            f"jpeg_decoder: got {name!r}; choose auto or one of {list(JPEG_DECODERS)}"
        )
    os.environ[JPEG_DECODER_ENV] = value
    return jpeg_decoder()


def max_pixels_limit(max_pixels: int | None = None) -> int:
    """The pixel limit: ``max_pixels``, else ``$DOTLOC_MAX_IMAGE_PIXELS``, else the default.

    Raises:
        ConfigError: the value is not a positive whole number, naming where it came from.
    """
    if max_pixels is None:
        text = os.environ.get(MAX_PIXELS_ENV, "").strip()
        if not text:
            return DEFAULT_MAX_PIXELS
        try:
            value = int(text)
        except ValueError:
            value = 0
        if value < 1:
            raise ConfigError(
                f"{MAX_PIXELS_ENV}={text!r}: give the largest image size to accept as a whole "
                f"number of pixels, e.g. {MAX_PIXELS_ENV}=400000000 (default {DEFAULT_MAX_PIXELS})."
            )
        return value
    if isinstance(max_pixels, bool) or not isinstance(max_pixels, (int, np.integer)) or (
        max_pixels < 1
    ):
        raise ConfigError(
            f"max_pixels={max_pixels!r}: give the largest image size to accept as a whole "
            f"number of pixels >= 1 (default {DEFAULT_MAX_PIXELS}), or null for the default."
        )
    return int(max_pixels)


def read_image(
    path: str | Path, decoder: str | None = None, max_pixels: int | None = None
) -> np.ndarray:
    """Read an image file as an H x W x 3 uint8 RGB array, turned upright by its EXIF orientation.

    Args:
        path: the image file.
        decoder: one of :data:`JPEG_DECODERS` for JPEG files (``"nvjpeg"`` decodes on a CUDA
            GPU, on the CPU where there is none); None: :func:`jpeg_decoder`.
        max_pixels: refuse a file declaring more pixels than this (before decoding it); None:
            :func:`max_pixels_limit` (``$DOTLOC_MAX_IMAGE_PIXELS``, else 100 million).

    Raises:
        DataError: the file is missing, empty, truncated, corrupt, not an image, or declares
            more pixels than the limit, naming it.
    """
    limit = max_pixels_limit(max_pixels)
    path = Path(path)
    data = read_user_bytes(path, "image file")
    if not data:
        raise DataError(
            f"image file {path} is empty (0 bytes): the copy is incomplete; copy or extract it "
            "again from the dataset archive"
        )
    size, orientation = _header(data)
    if size is not None and size[0] * size[1] > limit:
        width, height = size
        raise DataError(
            f"image file {path} declares {width}x{height} pixels ({width * height:,}), more than "
            f"the limit of {limit:,}: it may be a decompression bomb (a small file that "
            f"expands to gigabytes). If it is a genuine image, raise the limit: max_pixels="
            f"{width * height} (src/predict.py) or the environment variable "
            f"{MAX_PIXELS_ENV}={width * height}."
        )
    if data.startswith(_JPEG_START):
        image = _read_jpeg(data, path, decoder or jpeg_decoder())
    elif data.startswith(_PNG_START) and b"IEND" not in data[-16:]:
        raise DataError(f"PNG file {path} is truncated (no IEND chunk): copy it again")
    else:
        image = _to_rgb8(_cv2_decode(data, path), path)
    return _upright(image, orientation)


def _header(data: bytes) -> tuple[tuple[int, int] | None, int]:
    """(width, height) the file declares (None: unknown) and its EXIF orientation (1..8)."""
    size: tuple[int, int] | None = None
    exif: bytes | None = None
    try:
        if data.startswith(_PNG_START):
            size, exif = _png_header(data)
        elif data.startswith(_JPEG_START):
            size, exif = _jpeg_header(data)
        else:
            return _other_header(data)
    except (struct.error, IndexError, ValueError):
        return size, 1  # a damaged header: the decoder says what is wrong
    return size, _orientation(exif)


def _other_header(data: bytes) -> tuple[tuple[int, int] | None, int]:
    """WebP and TIFF: the size read from the file's own header (the true one, also beyond
    Pillow's limit), the orientation from Pillow's header read; other formats: Pillow's."""
    try:
        own = _webp_size(data) or _tiff_size(data)
    except (struct.error, IndexError, ValueError):
        own = None
    from PIL import Image

    if own is not None and own[0] * own[1] > int(Image.MAX_IMAGE_PIXELS or 0):
        return own, 1  # Pillow would refuse it with its own limit, not the declared size
    size, orientation = _pillow_header(data)
    return own or size, orientation


def _webp_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) from a WebP file's first chunk (VP8, VP8L or VP8X), None if no WebP."""
    if len(data) < 30 or data[:4] != b"RIFF" or data[8:12] != b"WEBP":
        return None
    kind = data[12:16]
    if kind == b"VP8X":  # canvas size minus one, 24-bit little-endian
        return (int.from_bytes(data[24:27], "little") + 1, int.from_bytes(data[27:30], "little") + 1)
    if kind == b"VP8L" and data[20] == 0x2F:  # 14-bit width and height minus one
        bits = int.from_bytes(data[21:25], "little")
        return ((bits & 0x3FFF) + 1, ((bits >> 14) & 0x3FFF) + 1)
    if kind == b"VP8 " and data[23:26] == b"\x9d\x01\x2a":  # key frame: 14-bit sizes
        width, height = struct.unpack_from("<HH", data, 26)
        return (width & 0x3FFF, height & 0x3FFF)
    return None


def _tiff_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) from a TIFF file's first image directory, None if no TIFF."""
    order = {b"II*\x00": "<", b"MM\x00*": ">"}.get(data[:4])
    if order is None:
        return None
    (offset,) = struct.unpack_from(order + "I", data, 4)
    (count,) = struct.unpack_from(order + "H", data, offset)
    found: dict[int, int] = {}
    for i in range(count):
        tag, kind, _, value = struct.unpack_from(order + "HHI4s", data, offset + 2 + 12 * i)
        if tag in (256, 257):  # ImageWidth, ImageLength: SHORT or LONG
            code = "H" if kind == 3 else "I"
            found[tag] = struct.unpack_from(order + code, value)[0]
    return (found[256], found[257]) if 256 in found and 257 in found else None


def _png_header(data: bytes) -> tuple[tuple[int, int] | None, bytes | None]:
    """Size from IHDR and the eXIf chunk, from the chunks before the image data."""
    size, exif, pos = None, None, len(_PNG_START)
    while pos + 8 <= len(data):
        length, kind = struct.unpack_from(">I4s", data, pos)
        body = data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            size = struct.unpack_from(">II", body)
        elif kind == b"eXIf":
            exif = body
        elif kind in (b"IDAT", b"IEND"):
            break
        pos += 12 + length
    return size, exif


def _jpeg_header(data: bytes) -> tuple[tuple[int, int] | None, bytes | None]:
    """Size from the start-of-frame segment and the APP1 EXIF block, before the scan data."""
    size, exif, pos = None, None, 2
    while pos + 4 <= len(data) and size is None:
        if data[pos] != 0xFF:
            break
        marker = data[pos + 1]
        if marker == 0xFF:  # fill byte
            pos += 1
            continue
        if marker == 0x01 or 0xD0 <= marker <= 0xD8:  # segments without a length
            pos += 2
            continue
        (length,) = struct.unpack_from(">H", data, pos + 2)
        body = data[pos + 4 : pos + 2 + length]
        if marker == 0xE1 and body.startswith(b"Exif\x00\x00") and exif is None:
            exif = body[6:]
        elif marker in _JPEG_SOF:
            height, width = struct.unpack_from(">HH", body, 1)
            size = (width, height)
        elif marker == 0xDA:  # start of scan: no frame header before it
            break
        pos += 2 + length
    return size, exif


def _pillow_header(data: bytes) -> tuple[tuple[int, int] | None, int]:
    """Size and orientation of the other formats (BMP, TIFF, WebP) from Pillow's header read."""
    from PIL import BmpImagePlugin, Image, TiffImagePlugin, WebPImagePlugin

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # Pillow's own bomb warning: we check the size
            with Image.open(io.BytesIO(data)) as image:
                size = image.size
                try:
                    orientation = int(image.getexif().get(_ORIENTATION_TAG, 1))
                except Exception:  # noqa: BLE001 - a broken EXIF block is no reason to fail
                    orientation = 1
    except Image.DecompressionBombError:
        # beyond Pillow's own limit, which Image.open enforces: read the header with the
        # format's plugin class itself (what Image.open does, less that check)
        for plugin in (
            BmpImagePlugin.BmpImageFile,
            TiffImagePlugin.TiffImageFile,
            WebPImagePlugin.WebPImageFile,
        ):
            try:
                with plugin(io.BytesIO(data)) as image:
                    return image.size, 1
            except Exception:  # noqa: BLE001, S112 - not this format: try the next
                continue
        return (2 * int(Image.MAX_IMAGE_PIXELS or 0) + 1, 1), 1  # at least this many
    except Exception:  # noqa: BLE001 - not readable by Pillow: the decoder says why
        return None, 1
    return size, orientation if 1 <= orientation <= 8 else 1


def _orientation(exif: bytes | None) -> int:
    """The orientation tag of a raw EXIF block (TIFF layout), 1 when absent or unreadable."""
    if not exif:
        return 1
    from PIL import Image

    try:
        parsed = Image.Exif()
        parsed.load(exif if exif.startswith(b"Exif") else b"Exif\x00\x00" + exif)
        value = int(parsed.get(_ORIENTATION_TAG, 1))
    except Exception:  # noqa: BLE001 - a broken EXIF block is no reason to fail
        return 1
    return value if 1 <= value <= 8 else 1


def _upright(image: np.ndarray, orientation: int) -> np.ndarray:
    """The stored pixels turned as EXIF ``orientation`` says (Pillow's ``exif_transpose``)."""
    if orientation == 1:
        return image
    turned = {
        2: lambda a: a[:, ::-1],  # mirrored left-right
        3: lambda a: a[::-1, ::-1],  # rotated 180
        4: lambda a: a[::-1],  # mirrored top-bottom
        5: lambda a: a.transpose(1, 0, 2),  # transposed
        6: lambda a: np.rot90(a, -1),  # to be turned 90 degrees clockwise
        7: lambda a: a[::-1, ::-1].transpose(1, 0, 2),  # transversed
        8: lambda a: np.rot90(a, 1),  # to be turned 90 degrees anticlockwise
    }[orientation](image)
    return np.ascontiguousarray(turned)


def decode_jpeg(data: bytes, name: str = "JPEG data", decoder: str | None = None) -> np.ndarray:
    """JPEG bytes as an H x W x 3 uint8 RGB array, with the decoder :func:`read_image` uses
    (``name`` names the data in errors)."""
    return _read_jpeg(data, Path(name), decoder or jpeg_decoder())


def _read_jpeg(data: bytes, path: Path, decoder: str) -> np.ndarray:
    if decoder not in JPEG_DECODERS:
        raise DataError(f"unknown JPEG decoder {decoder!r}; use one of {list(JPEG_DECODERS)}")
    if decoder == "nvjpeg":
        image = _nvjpeg_decode(data)
        if image is not None:
            return image
        decoder = "simplejpeg"  # no GPU here, or nvjpeg refused the file: the CPU decides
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


def _nvjpeg_decode(data: bytes) -> np.ndarray | None:
    """JPEG bytes decoded on the GPU by nvjpeg (torchvision), as an H x W x 3 array; None
    where that cannot be done (no CUDA, a loader worker process, a JPEG nvjpeg refuses), with
    one warning per reason, so that the caller decodes on the CPU."""
    import torch
    from torch.utils.data import get_worker_info

    reason = None
    if get_worker_info() is not None:  # asked first: a forked worker must not touch CUDA at all
        reason = "a loader worker process cannot use CUDA (set data.num_workers=0)"
    elif not torch.cuda.is_available():
        reason = "CUDA is not available"
    if reason is None:
        try:
            from torchvision.io import ImageReadMode
            from torchvision.io import decode_jpeg as gpu_decode

            encoded = torch.frombuffer(bytearray(data), dtype=torch.uint8)
            decoded = gpu_decode(encoded, mode=ImageReadMode.RGB, device="cuda")
            return decoded.permute(1, 2, 0).contiguous().cpu().numpy()
        except (RuntimeError, ValueError) as error:
            reason = f"nvjpeg could not decode a file ({str(error).splitlines()[0]})"
    if reason not in _warned_nvjpeg:
        _warned_nvjpeg.add(reason)
        warnings.warn(f"jpeg_decoder=nvjpeg: {reason}; decoding on the CPU", stacklevel=3)
    return None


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
