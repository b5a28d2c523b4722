"""Map image points to the ground: a ray through each pixel meets a flat ground plane.

Conventions (those of DJI telemetry):

* ``altitude_m``: height of the camera above the ground plane (the drone's relative altitude
  above the take-off point, with flat ground assumed).
* ``pitch_deg``: gimbal pitch, 0 = looking at the horizon, -90 = straight down (nadir).
* ``yaw_deg``: heading of the camera, degrees clockwise from north (0 = north, 90 = east).
* Camera roll is taken as zero (the gimbal levels the horizon).

World axes are east / north / up with the drone at (0, 0, altitude). With pitch -90 and yaw 0
the top of the image points north and its right edge east. Results are metres east and north of
the point below the drone and, when the drone's GPS position is known, latitude / longitude by
:func:`dotloc.video.geo.enu_to_latlon`. Pixels whose ray does not go down (at or above the
horizon) cannot meet the ground: they get NaN and are counted in ``n_above_horizon``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dotloc.errors import ConfigError
from dotloc.video.camera import PinholeCamera
from dotloc.video.geo import enu_to_latlon

# Rays flatter than this (the down component of a unit ray) are treated as not meeting the
# ground: they would land kilometres away, where the flat-ground assumption means nothing.
MIN_DOWN_COMPONENT = 1e-6


@dataclass(frozen=True)
class CameraPose:
    """Where the camera is and where it looks, for one frame (see module conventions)."""

    altitude_m: float
    pitch_deg: float = -90.0
    yaw_deg: float = 0.0
    lat: float = math.nan
    lon: float = math.nan

    @property
    def has_gps(self) -> bool:
        """True when latitude and longitude are known."""
        return math.isfinite(self.lat) and math.isfinite(self.lon)


@dataclass
class GroundPoints:
    """Ground positions of image points: metres east / north of the drone, and lat / lon."""

    east: np.ndarray
    north: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    n_above_horizon: int

    @property
    def valid(self) -> np.ndarray:
        """Boolean mask of points that met the ground."""
        return np.isfinite(self.east)


def camera_axes(pitch_deg: float, yaw_deg: float) -> np.ndarray:
    """3x3 matrix whose columns are the camera's right, down and forward axes in east/north/up."""
    p, y = math.radians(pitch_deg), math.radians(yaw_deg)
    heading = np.array([math.sin(y), math.cos(y), 0.0])
    up = np.array([0.0, 0.0, 1.0])
    forward = math.cos(p) * heading + math.sin(p) * up
    image_up = -math.sin(p) * heading + math.cos(p) * up
    right = np.array([math.cos(y), -math.sin(y), 0.0])
    return np.stack([right, -image_up, forward], axis=1)


def pixel_rays(points: np.ndarray, camera: PinholeCamera, pose: CameraPose) -> np.ndarray:
    """Ray directions (N, 3) in east/north/up (not normalised) through pixel points (N, >=2)."""
    n = camera.normalized(points)
    cam = np.concatenate([n, np.ones((n.shape[0], 1))], axis=1)
    return cam @ camera_axes(pose.pitch_deg, pose.yaw_deg).T


def map_to_ground(
    points: np.ndarray,
    camera: PinholeCamera,
    pose: CameraPose,
    target_height_m: float = 0.0,
) -> GroundPoints:
    """Ground positions of pixel points (N, >=2) seen by ``camera`` at ``pose``.

    ``target_height_m`` puts the intersected plane above the ground (for example 1.7 m for
    heads); the default maps onto the ground plane itself.
    """
    if not math.isfinite(pose.altitude_m):
        raise ConfigError(f"Camera altitude must be a finite number; got {pose.altitude_m}.")
    height = pose.altitude_m - target_height_m
    if height <= 0:
        raise ConfigError(
            f"Camera altitude {pose.altitude_m} m is not above the mapped plane "
            f"(target_height_m={target_height_m}); check the telemetry's relative altitude."
        )
    rays = pixel_rays(points, camera, pose)
    count = rays.shape[0]
    east = np.full(count, np.nan)
    north = np.full(count, np.nan)
    norm = np.linalg.norm(rays, axis=1) if count else np.zeros(0)
    down = rays[:, 2] < -MIN_DOWN_COMPONENT * norm
    t = height / -rays[down, 2]
    east[down] = t * rays[down, 0]
    north[down] = t * rays[down, 1]
    if pose.has_gps:
        lat, lon = enu_to_latlon(east, north, pose.lat, pose.lon)
    else:
        lat, lon = np.full(count, np.nan), np.full(count, np.nan)
    return GroundPoints(east, north, lat, lon, int(count - down.sum()))


def ground_to_pixel(
    east: np.ndarray, north: np.ndarray, camera: PinholeCamera, pose: CameraPose
) -> np.ndarray:
    """Pixel points (N, 2) where ground points (metres east / north of the drone) appear.

    The inverse of :func:`map_to_ground` for points in front of the camera; points behind it
    get NaN.
    """
    world = np.stack(
        [
            np.asarray(east, float),
            np.asarray(north, float),
            np.full(np.shape(east), -pose.altitude_m),
        ],
        axis=1,
    )
    cam = world @ camera_axes(pose.pitch_deg, pose.yaw_deg)
    out = np.full((cam.shape[0], 2), np.nan)
    front = cam[:, 2] > 0
    if front.any():
        out[front] = camera.project_normalized(cam[front, :2] / cam[front, 2:3])
    return out
