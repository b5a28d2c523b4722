"""The drone camera: a nadir pinhole model of a DJI Mini 2 at 4K, and its path over the world.

Pinhole model. The camera is :mod:`dotloc.video.camera`'s DJI Mini 2, the one focal length of
dotloc (:data:`~dotloc.video.camera.DJI_MINI_2_FOCAL_PX`: 83 deg is the diagonal FOV of the 4:3
sensor, see :meth:`~dotloc.video.camera.PinholeCamera.dji_mini_2`): looking straight down
from altitude ``h`` metres, one metre of ground spans ``f / h`` camera pixels
(:func:`camera_px_per_metre`).

World scale. The generator draws its world at :data:`WORLD_SCALE` = 4/5 of that scale:
:func:`pixels_per_metre` is ``WORLD_SCALE * f / h`` (41.7 px per world metre at 52 m). This is
the scale of every synthetic set and flight the recorded results were made with (generator
versions 1-4 read 83 deg as the horizontal FOV, which makes every length 4/5 of the camera's:
the sensor's width over its diagonal); it is kept so that the same configs render the same
pixels. A world metre is therefore 0.8 m on the camera's ground at the frame's altitude.

The head of a person seen from above is a disc of ``head_diameter_m`` = 0.15 world metres, which
is ``0.15 * WORLD_SCALE`` = 0.12 m on the camera's ground: its pixel size was calibrated against
the heads seen on UP-COUNT (12 px at 26 m, 2-3 px at 101 m; 0.12 m is also what a DJI Mini 2's
12 px at 26 m measure), not taken from a head's breadth. Its diameter is ``325.5 / h`` px
(:data:`HEAD_PX_AT_1M`, training's ``head_px_at_1m``): 12.5 px at 26 m, 5.4 px at 60 m, 3.2 px
at 101 m.

Every preset uses this 4K pixel scale: a smaller preset sees a smaller patch of ground (a crop of
the 4K frame), never a downscaled one.

Coordinates: world and view pixels share one scale; a pixel (col, row) has its centre at
(col, row), as in OpenCV and albumentations. A pose is the world position of the view's centre
and the view's rotation; ``view_to_world`` maps view pixels into the world canvas.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dotloc.video.camera import (
    DJI_MINI_2_FOCAL_PX,
    DJI_MINI_2_WIDTH_OVER_DIAGONAL,
    ground_px_per_metre,
)

#: The world's pixels per world metre over the camera's pixels per ground metre (see above).
WORLD_SCALE = DJI_MINI_2_WIDTH_OVER_DIAGONAL
#: World pixels per world metre at 1 m altitude (4K pixel scale).
FOCAL_PX = WORLD_SCALE * DJI_MINI_2_FOCAL_PX
#: Head disc diameter in world metres (the generator's default ``head_diameter_m``).
HEAD_DIAMETER_M = 0.15
#: Head diameter in pixels times the altitude in metres: training's ``head_px_at_1m``.
HEAD_PX_AT_1M = HEAD_DIAMETER_M * FOCAL_PX
FRAME_INTERVAL_S = 1.0  # UP-COUNT keeps one frame per second of video


def pixels_per_metre(altitude: float) -> float:
    """World pixels per world metre at ``altitude`` metres (4K pixel scale; see the module docs)."""
    return FOCAL_PX / float(altitude)


def camera_px_per_metre(altitude: float) -> float:
    """The camera's ground pixels per metre at ``altitude`` metres (a flight's ``pxPerMetre``)."""
    return ground_px_per_metre(float(altitude))


def head_diameter_px(altitude: float, head_diameter_m: float = HEAD_DIAMETER_M) -> float:
    """Head diameter in (4K-scale) pixels at ``altitude`` metres (``head_diameter_m`` in world
    metres)."""
    return head_diameter_m * pixels_per_metre(altitude)


@dataclass(frozen=True)
class CameraPose:
    """World position (x, y) of the view centre, in world pixels, and the view's rotation (rad)."""

    x: float
    y: float
    angle: float


def view_to_world(pose: CameraPose, view_size: tuple[int, int]) -> np.ndarray:
    """2x3 affine matrix mapping view pixels (u, v) to world pixels (cv2 WARP_INVERSE_MAP form)."""
    w, h = view_size
    c, s = math.cos(pose.angle), math.sin(pose.angle)
    uc, vc = (w - 1) / 2.0, (h - 1) / 2.0
    return np.array(
        [[c, -s, pose.x - (c * uc - s * vc)], [s, c, pose.y - (s * uc + c * vc)]], dtype=np.float64
    )


def world_to_view(points: np.ndarray, pose: CameraPose, view_size: tuple[int, int]) -> np.ndarray:
    """Map world points (N, 2) into view pixels (N, 2)."""
    w, h = view_size
    c, s = math.cos(pose.angle), math.sin(pose.angle)
    d = np.asarray(points, dtype=np.float64) - (pose.x, pose.y)
    u = c * d[:, 0] + s * d[:, 1] + (w - 1) / 2.0
    v = -s * d[:, 0] + c * d[:, 1] + (h - 1) / 2.0
    return np.stack([u, v], axis=1)


def view_corners_in_world(
    pose: CameraPose, view_size: tuple[int, int], margin: float
) -> np.ndarray:
    """The four corners (4, 2) of the view, grown by ``margin`` pixels, in world pixels."""
    w, h = view_size
    m = view_to_world(pose, view_size)
    corners = np.array(
        [
            [-margin, -margin],
            [w - 1 + margin, -margin],
            [w - 1 + margin, h - 1 + margin],
            [-margin, h - 1 + margin],
        ]
    )
    return corners @ m[:, :2].T + m[:, 2]


def sample_camera_path(
    rng: np.random.Generator, n_frames: int, view_size: tuple[int, int], px_per_m: float
) -> list[CameraPose]:
    """A drone path at one frame per second: hover, slow or fast drift, a gentle turn, a pan.

    Speeds are drawn in m/s (hover < 0.3, slow 0.5..2, fast 2..5) and converted to pixels per
    frame, but a step never exceeds 30 % of the view's short side, so consecutive frames always
    overlap (on the small preset a fast 4K drift would otherwise leave the view). Poses start at
    the origin; the scene builder shifts them into its canvas.
    """
    mode = rng.choice(3, p=[0.25, 0.45, 0.30])
    speed_mps = [rng.uniform(0.0, 0.3), rng.uniform(0.5, 2.0), rng.uniform(2.0, 5.0)][mode]
    limit = 0.3 * min(view_size)
    step = min(speed_mps * FRAME_INTERVAL_S * px_per_m, limit)
    heading = rng.uniform(0, 2 * math.pi)
    turn = rng.normal(0.0, math.radians(4.0))
    angle = rng.uniform(0, 2 * math.pi)
    pan = rng.normal(0.0, math.radians(1.5))
    poses, x, y = [], 0.0, 0.0
    for _ in range(n_frames):
        poses.append(CameraPose(x, y, angle))
        move = step * np.array([math.cos(heading), math.sin(heading)]) + rng.normal(
            0.0, 0.05 * step + 0.5, size=2
        )
        move *= min(1.0, limit / max(float(np.hypot(*move)), 1e-9))
        x += float(move[0])
        y += float(move[1])
        heading += turn + rng.normal(0.0, math.radians(2.0))
        angle += pan + rng.normal(0.0, math.radians(0.3))
    return poses
