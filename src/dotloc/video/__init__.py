"""The drone-video application layer: count people at a threshold line, track them, map them.

Everything here consumes per-frame detections, (N, 3) arrays of x, y, confidence in frame
pixels, and needs no model: numpy, scipy, OpenCV and matplotlib only.

* :mod:`~dotloc.video.line_counter`: the paper's tracking-free line counter and a track counter.
* :mod:`~dotloc.video.detections`: the (N, 3) detections arrays and the track view that
  counting and drawing read (the tracker itself lives in :mod:`dotloc.tracking`).
* :mod:`~dotloc.video.camera`, :mod:`~dotloc.video.ground_mapping`, :mod:`~dotloc.video.geo`:
  pinhole camera (DJI Mini 2 defaults, calibration files), pixel -> ground metres -> lat / lon.
* :mod:`~dotloc.video.telemetry` (entry point), :mod:`~dotloc.video.srt`,
  :mod:`~dotloc.video.telemetry_csv`: DJI SRT files and telemetry CSVs, read into
  :mod:`~dotloc.video.telemetry_samples`; :mod:`~dotloc.video.telemetry_checks`: unit checks.
* :mod:`~dotloc.video.rendering`, :mod:`~dotloc.video.outputs`, :mod:`~dotloc.video.video_io`:
  annotated frames with mini-map, density heatmaps, CSV / GeoJSON, video files.

Tracking is :mod:`dotloc.tracking` (the tracker, camera motion, appearance, and
:class:`~dotloc.tracking.video_counter.VideoCounter`, which drives a tracker, the line counter
and the mapping over a video). Asked of this package, ``Track``, ``Tracker``,
``CameraMotionEstimator``, ``VideoCounter``, ``FrameResult`` and ``VideoResult`` are forwarded
there with a DeprecationWarning (:mod:`dotloc.video.moved`).
"""

from typing import Any

from dotloc.video.camera import PinholeCamera, camera_from_config, ground_px_per_metre
from dotloc.video.detections import TrackView, as_detections
from dotloc.video.geo import enu_to_latlon, latlon_to_enu
from dotloc.video.ground_mapping import CameraPose, GroundPoints, ground_to_pixel, map_to_ground
from dotloc.video.line_counter import Crossing, LineCounter, PaperLineCounter
from dotloc.video.outputs import (
    MappedPoint,
    read_points_csv,
    write_points_csv,
    write_points_geojson,
)
from dotloc.video.rendering import annotate_frame, density_grid, draw_minimap, save_density_heatmap
from dotloc.video.srt import parse_srt, read_srt
from dotloc.video.telemetry import Telemetry, read_telemetry
from dotloc.video.video_io import VideoWriter, iter_frames, video_fps

__all__ = [
    "CameraPose",
    "Crossing",
    "GroundPoints",
    "LineCounter",
    "MappedPoint",
    "PaperLineCounter",
    "PinholeCamera",
    "Telemetry",
    "TrackView",
    "VideoWriter",
    "annotate_frame",
    "as_detections",
    "camera_from_config",
    "density_grid",
    "draw_minimap",
    "enu_to_latlon",
    "ground_px_per_metre",
    "ground_to_pixel",
    "iter_frames",
    "latlon_to_enu",
    "map_to_ground",
    "parse_srt",
    "read_points_csv",
    "read_srt",
    "read_telemetry",
    "save_density_heatmap",
    "video_fps",
    "write_points_csv",
    "write_points_geojson",
]


def __getattr__(name: str) -> Any:
    from dotloc.forwarding import forwarded
    from dotloc.tracking import camera_motion, tracker, video_counter
    from dotloc.video.moved import MOVED_NAMES

    if name not in MOVED_NAMES:
        raise AttributeError(f"module 'dotloc.video' has no attribute {name!r}")
    homes = {"camera_motion": camera_motion, "tracker": tracker, "video_counter": video_counter}
    return forwarded(homes[MOVED_NAMES[name]], name, __name__)
