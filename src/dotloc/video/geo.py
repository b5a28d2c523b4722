"""Local east/north metres <-> latitude/longitude around a reference point.

A local equirectangular approximation on the WGS84 ellipsoid: a north offset is divided by the
meridian radius of curvature M and an east offset by the prime-vertical radius N times cos(lat),
both taken at the reference latitude. Over the few hundred metres a drone frame covers the
error is far below a GPS fix's (about d^2 / R: ~0.2 m at 1 km, ~4 mm at 150 m); it is not
meant for distances of tens of kilometres or for the poles.
"""

from __future__ import annotations

import math

import numpy as np

WGS84_A = 6378137.0
WGS84_E2 = 6.69437999014e-3


def radii_of_curvature(lat_deg: float) -> tuple[float, float]:
    """Meridian (M) and prime-vertical (N) radii of curvature in metres at ``lat_deg``."""
    s2 = math.sin(math.radians(lat_deg)) ** 2
    w = math.sqrt(1.0 - WGS84_E2 * s2)
    return WGS84_A * (1.0 - WGS84_E2) / w**3, WGS84_A / w


def enu_to_latlon(
    east: np.ndarray, north: np.ndarray, lat0: float, lon0: float
) -> tuple[np.ndarray, np.ndarray]:
    """Latitude and longitude in degrees of points ``east``/``north`` metres from (lat0, lon0)."""
    m, n = radii_of_curvature(lat0)
    east, north = np.asarray(east, dtype=float), np.asarray(north, dtype=float)
    lat = lat0 + np.degrees(north / m)
    lon = lon0 + np.degrees(east / (n * math.cos(math.radians(lat0))))
    return lat, lon


def latlon_to_enu(
    lat: np.ndarray, lon: np.ndarray, lat0: float, lon0: float
) -> tuple[np.ndarray, np.ndarray]:
    """East and north metres of points (lat, lon) from (lat0, lon0); inverse of the above."""
    m, n = radii_of_curvature(lat0)
    lat, lon = np.asarray(lat, dtype=float), np.asarray(lon, dtype=float)
    dlon = (lon - lon0 + 180.0) % 360.0 - 180.0
    north = np.radians(lat - lat0) * m
    east = np.radians(dlon) * n * math.cos(math.radians(lat0))
    return east, north
