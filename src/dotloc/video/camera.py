"""Pinhole camera model with optional lens distortion, and the DJI Mini 2 defaults.

Pixel coordinates follow the rest of dotloc: x = column, y = row, in pixels of the frame the
detections were made on. The principal point defaults to the image centre ``(W / 2, H / 2)``.
Distortion uses OpenCV's model ``(k1, k2, p1, p2, k3)``; points are undistorted with
``cv2.undistortPoints``.

Calibration files
-----------------
``PinholeCamera.from_calibration_file`` reads either

* JSON (or a plain YAML mapping)::

      {"image_width": 3840, "image_height": 2160,
       "camera_matrix": [[fx, 0, cx], [0, fy, cy], [0, 0, 1]],
       "dist_coeffs": [k1, k2, p1, p2, k3]}

* an OpenCV ``FileStorage`` file (``.yml`` / ``.yaml`` / ``.xml`` with ``!!opencv-matrix``
  nodes), as written by OpenCV's calibration sample, with the same keys.

``dist_coeffs`` may also be called ``distortion_coefficients`` and may be omitted (no
distortion). ``image_width`` / ``image_height`` are required: they say which resolution the
matrix belongs to, so that :meth:`PinholeCamera.scaled` can adapt it to the video's frames.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from dotloc.errors import ConfigError, DataError

# DJI Mini 2 (DJI's specification sheet, dji.com/mini-2/specs): 1/2.3" CMOS, 12 MP 4:3 stills
# (4000 x 3000), FOV 83 degrees, 24 mm (35 mm-equivalent) lens, f/2.8; 4K video 3840 x 2160.
# The one focal length of dotloc: see DJI_MINI_2_FOCAL_PX and PinholeCamera.dji_mini_2.
DJI_MINI_2_DIAGONAL_FOV_DEG = 83.0
DJI_MINI_2_SENSOR_ASPECT = 4.0 / 3.0
DJI_MINI_2_VIDEO_SIZE = (3840, 2160)
#: The 4:3 sensor's width over its diagonal (4/5): horizontal and diagonal extents of a frame
#: that spans the sensor's full width.
DJI_MINI_2_WIDTH_OVER_DIAGONAL = DJI_MINI_2_SENSOR_ASPECT / math.hypot(DJI_MINI_2_SENSOR_ASPECT, 1.0)
#: Focal length in pixels of 4K (3840 px wide) video: 83 degrees is the sensor's diagonal, the
#: 16:9 video keeps its full width, so ``f = 1920 / (tan(41.5 deg) * 4 / 5)`` (see
#: :meth:`PinholeCamera.dji_mini_2`).
DJI_MINI_2_FOCAL_PX = (DJI_MINI_2_VIDEO_SIZE[0] / 2.0) / (
    math.tan(math.radians(DJI_MINI_2_DIAGONAL_FOV_DEG) / 2.0) * DJI_MINI_2_WIDTH_OVER_DIAGONAL
)


def ground_px_per_metre(altitude_m: float, focal_px: float = DJI_MINI_2_FOCAL_PX) -> float:
    """Pixels per metre of flat ground seen straight down from ``altitude_m`` metres.

    ``focal_px`` defaults to the DJI Mini 2 at 4K (:data:`DJI_MINI_2_FOCAL_PX`); give the focal
    length of the frames' resolution otherwise (:meth:`PinholeCamera.scaled`).

    Raises:
        ConfigError: the altitude is not a positive number of metres.
    """
    if not (isinstance(altitude_m, (int, float)) and math.isfinite(altitude_m) and altitude_m > 0):
        raise ConfigError(f"altitude must be a positive number of metres; got {altitude_m!r}.")
    return float(focal_px) / float(altitude_m)


# cv2.undistortPoints defaults to 5 iterations, which leaves pixel-level error near the corners
# of wide lenses; iterate to convergence instead.
_UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)


@dataclass(frozen=True)
class PinholeCamera:
    """Intrinsics of a pinhole camera for frames of ``width`` x ``height`` pixels.

    ``dist`` holds OpenCV distortion coefficients ``(k1, k2, p1, p2, k3)`` or is ``None``.
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    dist: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if not (self.fx > 0 and self.fy > 0):
            raise ConfigError(
                f"Camera focal lengths must be positive; got fx={self.fx}, fy={self.fy}."
            )
        if self.width <= 0 or self.height <= 0:
            raise ConfigError(
                f"Camera image size must be positive; got {self.width}x{self.height}."
            )
        if self.dist is not None:
            d = tuple(float(v) for v in self.dist)
            if len(d) not in (4, 5, 8, 12, 14):
                raise ConfigError(
                    f"Camera dist must hold 4, 5, 8, 12 or 14 OpenCV coefficients; got {len(d)}."
                )
            object.__setattr__(self, "dist", d if any(v != 0.0 for v in d) else None)

    @property
    def matrix(self) -> np.ndarray:
        """The 3x3 camera matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @classmethod
    def from_fov(
        cls,
        width: int,
        height: int,
        hfov_deg: float | None = None,
        vfov_deg: float | None = None,
        dfov_deg: float | None = None,
        dist: tuple[float, ...] | None = None,
    ) -> PinholeCamera:
        """Square-pixel, centred camera from one field of view: horizontal, vertical or diagonal."""
        given = [
            (fov, half)
            for fov, half in (
                (hfov_deg, width / 2.0),
                (vfov_deg, height / 2.0),
                (dfov_deg, math.hypot(width, height) / 2.0),
            )
            if fov is not None
        ]
        if len(given) != 1:
            raise ConfigError("Give exactly one of hfov_deg, vfov_deg, dfov_deg.")
        fov, half_extent = given[0]
        if not 0.0 < fov < 180.0:
            raise ConfigError(f"A field of view must lie in (0, 180) degrees; got {fov}.")
        f = half_extent / math.tan(math.radians(fov) / 2.0)
        return cls(f, f, width / 2.0, height / 2.0, int(width), int(height), dist)

    @classmethod
    def dji_mini_2(cls, width: int = 3840, height: int = 2160) -> PinholeCamera:
        """Nominal DJI Mini 2 video camera (no distortion), for frames of ``width`` x ``height``.

        Source: DJI's specification sheet (dji.com/mini-2/specs): 1/2.3" CMOS (about 6.2 x
        4.6 mm, 4:3, 4000 x 3000 px stills, 7.7 mm diagonal), lens FOV 83 deg, 35 mm-format
        equivalent 24 mm, f/2.8; video 4K 3840 x 2160.

        83 deg is the *diagonal* field of view, as camera makers quote it: a 24 mm-equivalent
        lens spans ``2 atan(21.6 / 24)`` = 84 deg over the 43.3 mm full-frame diagonal, while
        83 deg across the frame's *width* would be a 20 mm-equivalent lens (``18 / tan(41.5
        deg)``) and contradict the 24 mm. Over the 4:3 sensor the width is 4/5 of the diagonal,
        so the horizontal half-angle is ``atan(tan(41.5 deg) * 4 / 5)`` = 35.3 deg (HFOV 70.6
        deg). 16:9 video keeps the sensor's full width (4000 px resampled to 3840) and crops
        its height, so ``fx = fy = 1920 / tan(35.3 deg)`` = 2712.7 px at 4K
        (:data:`DJI_MINI_2_FOCAL_PX`, VFOV 43.4 deg), principal point at the centre: one metre
        of ground seen straight down from ``h`` metres spans ``2712.7 / h`` px
        (:func:`ground_px_per_metre`). Other video sizes of the same 16:9 aspect are scaled.
        These are nominal values: calibrate the actual camera (for example with OpenCV's
        chessboard calibration) for accurate mapping, and use :meth:`from_calibration_file`.
        """
        w4k, h4k = DJI_MINI_2_VIDEO_SIZE
        f = DJI_MINI_2_FOCAL_PX
        cam = cls(f, f, w4k / 2.0, h4k / 2.0, w4k, h4k)
        return cam if (width, height) == (w4k, h4k) else cam.scaled(width, height)

    @classmethod
    def from_calibration_file(cls, path: str | Path) -> PinholeCamera:
        """Read a calibration file (JSON, plain YAML or OpenCV FileStorage; see module docs)."""
        path = Path(path)
        if not path.is_file():
            raise DataError(f"Camera calibration file {path} does not exist.")
        text = path.read_text(encoding="utf-8", errors="replace")
        suffix = path.suffix.lower()
        if "opencv-matrix" in text or text.lstrip().startswith("%YAML") or suffix == ".xml":
            data = _read_opencv_storage(path)
        elif suffix in (".json", ".yml", ".yaml"):
            data = _parse_mapping(text, suffix, path)
        else:
            raise DataError(
                f"Camera calibration file {path}: unknown extension {path.suffix!r}; "
                "use .json, .yml, .yaml or .xml."
            )
        return cls._from_mapping(data, path)

    @classmethod
    def _from_mapping(cls, data: object, path: Path) -> PinholeCamera:
        if not isinstance(data, dict):
            raise DataError(f"Camera calibration file {path} must hold a mapping of keys.")
        for key in ("camera_matrix", "image_width", "image_height"):
            if data.get(key) is None:
                raise DataError(
                    f"Camera calibration file {path} lacks '{key}'; it needs camera_matrix "
                    "(3x3), image_width, image_height and optionally dist_coeffs."
                )
        try:
            k = np.asarray(data["camera_matrix"], dtype=float)
        except (TypeError, ValueError) as err:
            raise DataError(
                f"Camera calibration file {path}: camera_matrix is not numeric."
            ) from err
        if k.size != 9:
            raise DataError(
                f"Camera calibration file {path}: camera_matrix must be 3x3; got {k.size} values."
            )
        k = k.reshape(3, 3)
        dist = data.get("dist_coeffs", data.get("distortion_coefficients"))
        dist_t = None if dist is None else tuple(np.asarray(dist, dtype=float).ravel().tolist())
        try:
            return cls(
                float(k[0, 0]),
                float(k[1, 1]),
                float(k[0, 2]),
                float(k[1, 2]),
                int(data["image_width"]),
                int(data["image_height"]),
                dist_t,
            )
        except ConfigError as err:
            raise DataError(f"Camera calibration file {path}: {err}") from err

    def scaled(self, width: int, height: int) -> PinholeCamera:
        """The same camera for frames resampled to ``width`` x ``height`` (same aspect ratio).

        Distortion coefficients act on normalised coordinates, so they are unchanged.
        """
        if abs(width / height - self.width / self.height) > 0.01 * self.width / self.height:
            raise ConfigError(
                f"Cannot scale a {self.width}x{self.height} camera to {width}x{height} frames: "
                "the aspect ratio differs (a crop). Calibrate the camera at the video's resolution."
            )
        sx, sy = width / self.width, height / self.height
        return replace(
            self,
            fx=self.fx * sx,
            fy=self.fy * sy,
            cx=self.cx * sx,
            cy=self.cy * sy,
            width=int(width),
            height=int(height),
        )

    def normalized(self, points: np.ndarray) -> np.ndarray:
        """Undistorted normalised image coordinates ``(x', y')`` (N, 2) of pixel points (N, >=2)."""
        pts = np.asarray(points, dtype=np.float64)
        if pts.size == 0:
            return np.zeros((0, 2))
        pts = np.atleast_2d(pts)[:, :2]
        if self.dist is None:
            return np.stack(
                [(pts[:, 0] - self.cx) / self.fx, (pts[:, 1] - self.cy) / self.fy], axis=1
            )
        out = cv2.undistortPoints(
            pts.reshape(-1, 1, 2),
            self.matrix,
            np.asarray(self.dist),
            R=None,
            P=None,
            criteria=_UNDISTORT_CRITERIA,
        )
        return out.reshape(-1, 2)

    def project_normalized(self, normalized: np.ndarray) -> np.ndarray:
        """Pixel points (N, 2) of normalised coordinates (N, 2), applying distortion."""
        n = np.asarray(normalized, dtype=np.float64).reshape(-1, 2)
        if n.shape[0] == 0:
            return np.zeros((0, 2))
        obj = np.concatenate([n, np.ones((n.shape[0], 1))], axis=1)
        dist = np.zeros(5) if self.dist is None else np.asarray(self.dist)
        px, _ = cv2.projectPoints(obj, np.zeros(3), np.zeros(3), self.matrix, dist)
        return px.reshape(-1, 2)


def _parse_mapping(text: str, suffix: str, path: Path) -> object:
    """A calibration file's JSON (``.json``) or plain YAML text, parsed."""
    import yaml  # PyYAML, only for calibration files

    kind, parse, error = (
        ("JSON", json.loads, json.JSONDecodeError)
        if suffix == ".json"
        else ("YAML", yaml.safe_load, yaml.YAMLError)
    )
    try:
        return parse(text)
    except error as err:
        raise DataError(f"Camera calibration file {path} is not valid {kind}: {err}.") from err


def _read_opencv_storage(path: Path) -> dict:
    try:
        fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    except (cv2.error, SystemError) as err:
        raise DataError(
            f"Camera calibration file {path} cannot be parsed by OpenCV: {err}."
        ) from err
    if not fs.isOpened():
        raise DataError(f"Camera calibration file {path} cannot be opened by OpenCV FileStorage.")
    data: dict = {}
    try:
        for key in ("camera_matrix", "dist_coeffs", "distortion_coefficients"):
            node = fs.getNode(key)
            if not node.empty():
                data[key] = node.mat()
        for key in ("image_width", "image_height"):
            node = fs.getNode(key)
            if not node.empty():
                data[key] = node.real()
    except cv2.error as err:
        raise DataError(
            f"Camera calibration file {path}: unexpected OpenCV node layout: {err}."
        ) from err
    finally:
        fs.release()
    return data


PRESETS = {"dji_mini_2": PinholeCamera.dji_mini_2}


def camera_from_config(config: Mapping[str, Any]) -> PinholeCamera:
    """A camera from a config mapping (e.g. a Hydra ``video.camera`` node), by the first of:

    * ``calibration_file``: :meth:`PinholeCamera.from_calibration_file`;
    * ``fx``, ``fy`` (``cx``, ``cy`` default to the centre), ``width``, ``height``, ``dist``;
    * ``hfov_deg`` / ``vfov_deg`` / ``dfov_deg`` with ``width``, ``height``, ``dist``;
    * ``preset`` (default ``"dji_mini_2"``) at ``width`` x ``height`` (default 3840 x 2160).
    """
    cfg = {k: v for k, v in dict(config).items() if v is not None}
    if "calibration_file" in cfg:
        return PinholeCamera.from_calibration_file(cfg["calibration_file"])
    dist = tuple(cfg["dist"]) if "dist" in cfg else None
    if "fx" in cfg:
        try:
            w, h = int(cfg["width"]), int(cfg["height"])
        except KeyError as err:
            raise ConfigError(f"Camera config with fx needs {err.args[0]}.") from None
        fx = float(cfg["fx"])
        return PinholeCamera(
            fx,
            float(cfg.get("fy", fx)),
            float(cfg.get("cx", w / 2)),
            float(cfg.get("cy", h / 2)),
            w,
            h,
            dist,
        )
    fovs = {k: float(cfg[k]) for k in ("hfov_deg", "vfov_deg", "dfov_deg") if k in cfg}
    if fovs:
        if "width" not in cfg or "height" not in cfg:
            raise ConfigError("Camera config with a field of view needs width and height.")
        return PinholeCamera.from_fov(int(cfg["width"]), int(cfg["height"]), dist=dist, **fovs)
    preset = cfg.get("preset", "dji_mini_2")
    if preset not in PRESETS:
        raise ConfigError(f"Unknown camera preset {preset!r}; choose one of {sorted(PRESETS)}.")
    return PRESETS[preset](int(cfg.get("width", 3840)), int(cfg.get("height", 2160)))
