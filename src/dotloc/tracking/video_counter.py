"""The drone-video application: count people at the threshold line and map them.

:class:`VideoCounter` consumes ``(frame, detections)`` pairs (a BGR frame, or ``None``, and an
(N, 3) array of x, y, confidence in that frame's pixels) and, per frame:

1. counts line crossings, by tracks (``counter="tracks"``: :class:`~dotloc.tracking.tracker.Tracker`
   plus :class:`~dotloc.video.line_counter.LineCounter`) or by the paper's tracking-free rule
   (``counter="paper"``: :class:`~dotloc.video.line_counter.PaperLineCounter`);
2. with a camera and a pose (telemetry interpolated to the frame, or a fixed ``pose``), maps
   every detection to metres on the ground and, with GPS, to latitude / longitude;
3. optionally draws the annotated frame: red dots, the white line, track tails, the counts
   and the mini-map.

:meth:`VideoCounter.run` does this for a whole sequence and writes into ``out_dir``:
``annotated.mp4`` (when frames are given), ``positions.csv`` / ``positions.geojson`` (every
detection of every frame), ``crossings.csv`` / ``crossings.geojson`` (one row per counted
person, mapped where they crossed the line: the paper's map of people) and ``density.png``
(crowd density of the counted people over the ground).

The map frame: with GPS, metres east / north of the drone's first GPS position, so positions of
all frames share one map; without GPS, metres relative to the drone in each frame (meaningful
across frames only while the drone hovers).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np

from dotloc.errors import ConfigError
from dotloc.tracking.track_log import TrackLog
from dotloc.tracking.tracker import Track, Tracker
from dotloc.video.camera import PinholeCamera, ground_px_per_metre
from dotloc.video.detections import as_detections
from dotloc.video.geo import latlon_to_enu
from dotloc.video.ground_mapping import CameraPose, map_to_ground
from dotloc.video.line_counter import Crossing, LineCounter, PaperLineCounter
from dotloc.video.outputs import (
    MappedPoint,
    PointStreamWriter,
    write_points_csv,
    write_points_geojson,
)
from dotloc.video.rendering import annotate_frame, save_density_heatmap
from dotloc.video.telemetry_checks import (
    MAX_ALTITUDE_M,
    check_default_pitch,
    check_time_span,
)
from dotloc.video.telemetry_samples import Telemetry
from dotloc.video.video_io import VideoWriter

CounterKind = Literal["tracks", "paper"]
# Frames whose camera is less than this above the mapped plane (the drone still on the
# ground, a missing altitude) are not mapped; they are counted in the notes.
MIN_ALTITUDE_M = 0.5


def check_fixed_pose(pose: CameraPose) -> None:
    """Refuse a fixed pose (``video.pose``) in the wrong unit: pitch in radians or out of
    [-90, 0] degrees, an altitude beyond any drone's ceiling."""
    check_default_pitch(pose.pitch_deg, "video.pose.pitch_deg")
    alt = pose.altitude_m
    if not (isinstance(alt, (int, float)) and math.isfinite(alt)) or abs(alt) > MAX_ALTITUDE_M:
        raise ConfigError(
            f"video.pose.altitude_m={alt!r}: give the height above the take-off point in metres "
            f"(at most {MAX_ALTITUDE_M:g}; is it in feet?)."
        )


@dataclass
class FrameResult:
    """What one frame produced. ``points`` are all detections, ``crossings`` the new counts."""

    frame: int
    time_s: float
    detections: np.ndarray
    tracks: list[Track]
    points: list[MappedPoint]
    crossings: list[MappedPoint]
    counts: dict[str, int]
    pose: CameraPose | None
    n_above_horizon: int = 0
    annotated: np.ndarray | None = None


@dataclass
class VideoResult:
    """A processed sequence: final counts, the counted people, written files and notes."""

    counts: dict[str, int]
    crossings: list[MappedPoint]
    n_frames: int
    frames: list[FrameResult] = field(default_factory=list)
    outputs: dict[str, Path] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    n_above_horizon: int = 0
    track_log: TrackLog | None = None


class VideoCounter:
    """Count and map people in a drone video from per-frame detections (see module docs).

    ``counter``: ``"tracks"`` (``tracker``, default ``Tracker()``) or ``"paper"`` (nearest
    neighbour within ``paper_radius`` px; ``tracker`` unused). ``line_y``: the line's pixel row
    (default: frame centre). ``camera`` with ``telemetry`` (interpolated per frame) or a fixed
    ``pose`` enables ground mapping; a camera calibrated at another resolution of the same
    aspect is scaled to the frames. ``fps`` is the video's frame rate and ``frame_step`` the
    spacing of the frames fed in (``3`` when every third video frame is processed): frame
    numbers in the results and outputs are video frame numbers, times are ``frame / fps``.
    ``target_height_m`` maps onto a plane above the ground (e.g. 1.7 for heads).
    ``duration_s``, the whole video's length when known, lets a telemetry time column without
    unit be checked against it (:func:`~dotloc.video.telemetry_checks.check_time_span`); a
    fixed ``pose`` is checked like telemetry (altitude, pitch in degrees in [-90, 0]), and
    ``line_y`` against the frame on the first frame.
    """

    def __init__(
        self,
        counter: CounterKind = "tracks",
        tracker: Tracker | None = None,
        line_y: float | None = None,
        paper_radius: float = 20.0,
        camera: PinholeCamera | None = None,
        telemetry: Telemetry | None = None,
        pose: CameraPose | None = None,
        fps: float = 30.0,
        frame_step: int = 1,
        target_height_m: float = 0.0,
        render: bool = True,
        minimap_size: float = 0.3,
        heatmap_cell_m: float = 1.0,
        heatmap_sigma_m: float = 2.0,
        duration_s: float | None = None,
    ) -> None:
        if counter not in ("tracks", "paper"):
            raise ConfigError(f"Unknown counter {counter!r}; choose 'tracks' or 'paper'.")
        if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0) or frame_step < 1:
            raise ConfigError(f"fps must be positive and frame_step >= 1; got {fps}, {frame_step}.")
        if (telemetry is not None or pose is not None) and camera is None:
            raise ConfigError(
                "Ground mapping needs a camera: pass camera= (e.g. PinholeCamera.dji_mini_2())."
            )
        if pose is not None:
            check_fixed_pose(pose)
        if telemetry is not None and duration_s is not None:
            check_time_span(telemetry, float(duration_s))
        self.counter_kind = counter
        self.tracker = (tracker or Tracker()) if counter == "tracks" else None
        self.track_log = TrackLog() if self.tracker is not None else None
        self.line_counter: LineCounter | PaperLineCounter = (
            LineCounter(line_y) if counter == "tracks" else PaperLineCounter(line_y, paper_radius)
        )
        self.camera = camera
        self.telemetry = telemetry
        self.fixed_pose = pose
        self.fps = float(fps)
        self.frame_step = int(frame_step)
        self.target_height_m = target_height_m
        self.render = render
        self.minimap_size = minimap_size
        self.heatmap_cell_m = heatmap_cell_m
        self.heatmap_sigma_m = heatmap_sigma_m
        self.frame_index = -1
        self.frame_size: tuple[int, int] | None = None
        self.origin: tuple[float, float] | None = None
        self.crossings: list[MappedPoint] = []
        self.notes: list[str] = list(telemetry.notes) if telemetry is not None else []
        self.n_above_horizon = 0
        self._frames_outside_telemetry = 0
        self._frames_without_altitude = 0
        self._poses: dict[int, CameraPose | None] = {}
        self._frame_camera: PinholeCamera | None = None

    @property
    def counts(self) -> dict[str, int]:
        """Running counts per direction."""
        return self.line_counter.counts

    @property
    def line_y(self) -> float | None:
        """The threshold line's pixel row (known after the first frame)."""
        return self.line_counter.line_y

    def _setup_size(self, frame: np.ndarray | None, frame_size: tuple[int, int] | None) -> None:
        size = (frame.shape[1], frame.shape[0]) if frame is not None else frame_size
        if size is None:
            if self.camera is None:
                raise ConfigError("Without frames, give frame_size=(width, height) or a camera.")
            size = (self.camera.width, self.camera.height)
        if self.frame_size is None:
            self.frame_size = (int(size[0]), int(size[1]))
            if self.camera is not None:
                cam = self.camera
                if (cam.width, cam.height) != self.frame_size:
                    self._frame_camera = cam.scaled(*self.frame_size)
                    self.notes.append(
                        f"camera intrinsics for {cam.width}x{cam.height} scaled to the "
                        f"{self.frame_size[0]}x{self.frame_size[1]} frames"
                    )
                else:
                    self._frame_camera = cam
        elif tuple(size) != self.frame_size:
            raise ConfigError(
                f"Frame {self.frame_index} is {size[0]}x{size[1]}, earlier frames were "
                f"{self.frame_size[0]}x{self.frame_size[1]}."
            )

    def _pose(self, index: int) -> CameraPose | None:
        if self.telemetry is not None:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                pose = self.telemetry.poses_at_frames([index], self.fps)[0]
            self._frames_outside_telemetry += int(bool(caught))
        else:
            pose = self.fixed_pose
        if pose is not None and not (
            math.isfinite(pose.altitude_m)
            and pose.altitude_m > self.target_height_m + MIN_ALTITUDE_M
        ):
            self._frames_without_altitude += 1
            pose = None
        if pose is not None and pose.has_gps and self.origin is None:
            self.origin = (pose.lat, pose.lon)
        return pose

    def _px_per_m(self, pose: CameraPose | None) -> float | None:
        """The frame's ground pixels per metre for the tracker: the camera's focal length in
        the frames' pixels over the height above the mapped plane (``None`` without a pose,
        which keeps the tracker's own scale)."""
        if pose is None or self._frame_camera is None:
            return None
        height = pose.altitude_m - self.target_height_m
        return ground_px_per_metre(height, self._frame_camera.fx)

    def _map_xy(
        self,
        pose: CameraPose | None,
        lat: np.ndarray,
        lon: np.ndarray,
        east: np.ndarray,
        north: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Map-frame coordinates (see module docs) of mapped points."""
        if self.origin is not None and pose is not None and pose.has_gps:
            return latlon_to_enu(lat, lon, *self.origin)
        return east, north

    def _mapped(
        self,
        index: int,
        time_s: float,
        det: np.ndarray,
        track_ids: np.ndarray,
        pose: CameraPose | None,
    ) -> tuple[list[MappedPoint], int, np.ndarray]:
        n = det.shape[0]
        east = north = lat = lon = np.full(n, math.nan)
        above = 0
        if pose is not None and self._frame_camera is not None and n:
            g = map_to_ground(det[:, :2], self._frame_camera, pose, self.target_height_m)
            east, north, lat, lon, above = g.east, g.north, g.lat, g.lon, g.n_above_horizon
        points = [
            MappedPoint(
                frame=index,
                track_id=int(track_ids[i]),
                x_px=float(det[i, 0]),
                y_px=float(det[i, 1]),
                east_m=float(east[i]),
                north_m=float(north[i]),
                lat=float(lat[i]),
                lon=float(lon[i]),
                confidence=float(det[i, 2]),
                time_s=time_s,
            )
            for i in range(n)
        ]
        mx, my = self._map_xy(pose, lat, lon, east, north)
        return points, above, np.stack([mx, my], axis=1) if n else np.zeros((0, 2))

    def _map_crossings(self, crossings: list[Crossing]) -> list[MappedPoint]:
        out = []
        for c in crossings:
            pose = self._poses.get(c.frame)
            det = np.array([[c.x, c.y, c.confidence]])
            pts, _, _ = self._mapped(c.frame, c.frame / self.fps, det, np.array([c.track_id]), pose)
            p = pts[0]
            out.append(MappedPoint(**{**p.__dict__, "direction": c.direction}))
        return out

    def _crossing_map_xy(self) -> np.ndarray:
        if not self.crossings:
            return np.zeros((0, 2))
        if self.origin is not None:
            lat = np.array([p.lat for p in self.crossings])
            lon = np.array([p.lon for p in self.crossings])
            return np.stack(latlon_to_enu(lat, lon, *self.origin), axis=1)
        return np.array([(p.east_m, p.north_m) for p in self.crossings])

    def step(
        self,
        frame: np.ndarray | None,
        detections: np.ndarray | None,
        frame_size: tuple[int, int] | None = None,
    ) -> FrameResult:
        """Process the next frame (``frame`` may be ``None``: then give ``frame_size`` once)."""
        self.frame_index += 1
        index = self.frame_index * self.frame_step
        time_s = index / self.fps
        self._setup_size(frame, frame_size)
        height = self.frame_size[1]
        det = as_detections(detections)
        pose = self._pose(index)
        self._poses[index] = pose
        track_ids = np.full(det.shape[0], -1)
        tracks: list[Track] = []
        if self.tracker is not None:
            self.tracker.update(det, frame, self._px_per_m(pose))
            self.track_log.record(self.tracker)
            new = self.line_counter.update(self.tracker.tracks, index, height)
            self.line_counter.forget(t.id for t in self.tracker.tracks)
            tracks = [
                replace(t, history=list(t.history)) for t in self.tracker.tracks if t.confirmed
            ]
            for t in tracks:
                if t.missed == 0:
                    track_ids[t.detection_index] = t.id
        else:
            new = self.line_counter.update(det, index, height)
        points, above, current_xy = self._mapped(index, time_s, det, track_ids, pose)
        self.n_above_horizon += above
        crossings = self._map_crossings(new)
        self.crossings.extend(crossings)
        annotated = None
        if self.render and frame is not None:
            minimap = None
            if pose is not None and self._frame_camera is not None:
                drone = (0.0, 0.0)
                if self.origin is not None and pose.has_gps:
                    drone = tuple(float(v) for v in latlon_to_enu(pose.lat, pose.lon, *self.origin))
                minimap = {
                    "mapped": self._crossing_map_xy(),
                    "current": current_xy,
                    "drone": drone,
                    "heading_deg": pose.yaw_deg,
                    "size_frac": self.minimap_size,
                }
            annotated = annotate_frame(frame, det, tracks, self.line_y, self.counts, minimap)
        return FrameResult(
            index, time_s, det, tracks, points, crossings, self.counts, pose, above, annotated
        )

    def run(
        self,
        source: Iterable[tuple[np.ndarray | None, np.ndarray | None]],
        out_dir: str | Path | None = None,
        frame_size: tuple[int, int] | None = None,
        write_video: bool = True,
        keep_frames: bool = False,
    ) -> VideoResult:
        """Process a whole sequence of ``(frame, detections)``; write the outputs to ``out_dir``.

        ``keep_frames`` keeps every :class:`FrameResult` (without its annotated image) in the
        result; leave it off for long videos, the CSV / GeoJSON are streamed to disk.
        """
        outputs: dict[str, Path] = {}
        frames: list[FrameResult] = []
        out = Path(out_dir) if out_dir is not None else None
        video = (
            VideoWriter(out / "annotated.mp4", self.fps / self.frame_step)
            if out is not None and write_video and self.render
            else None
        )
        stream = (
            PointStreamWriter(out / "positions.csv", out / "positions.geojson")
            if out is not None
            else None
        )
        try:
            for frame, detections in source:
                result = self.step(frame, detections, frame_size)
                if video is not None and result.annotated is not None:
                    video.write(result.annotated)
                if stream is not None:
                    stream.write(result.points)
                if keep_frames:
                    result.annotated = None
                    frames.append(result)
        finally:
            if video is not None:
                video.close()
            if stream is not None:
                stream.close()
        notes = list(self.notes)
        if self.tracker is not None and self.tracker.motion_failures:
            notes.append(
                f"camera motion could not be estimated in {self.tracker.motion_failures} frame(s)"
            )
        if self._frames_outside_telemetry:
            notes.append(
                f"{self._frames_outside_telemetry} frame(s) lie outside the telemetry's time span"
            )
        if self._frames_without_altitude:
            notes.append(
                f"{self._frames_without_altitude} frame(s) had no usable altitude (missing, or less "
                f"than {MIN_ALTITUDE_M} m above the mapped plane): their detections were not mapped"
            )
        if self.n_above_horizon:
            notes.append(
                f"{self.n_above_horizon} detection(s) above the horizon could not be mapped"
            )
        if out is not None:
            if video is not None and video.frames:
                outputs["video"] = video.path
            outputs["positions_csv"] = out / "positions.csv"
            outputs["positions_geojson"] = out / "positions.geojson"
            outputs["crossings_csv"] = write_points_csv(self.crossings, out / "crossings.csv")
            outputs["crossings_geojson"] = write_points_geojson(
                self.crossings, out / "crossings.geojson"
            )
            xy = self._crossing_map_xy()
            if len(xy) and np.isfinite(xy).all(axis=1).any():
                save_density_heatmap(
                    xy[:, 0],
                    xy[:, 1],
                    out / "density.png",
                    self.heatmap_cell_m,
                    self.heatmap_sigma_m,
                    title="Density of counted people",
                )
                outputs["density_png"] = out / "density.png"
            else:
                notes.append(
                    "no counted person could be mapped to the ground: density.png not written"
                )
        return VideoResult(
            self.counts,
            list(self.crossings),
            self.frame_index + 1,
            frames,
            outputs,
            notes,
            self.n_above_horizon,
            self.track_log,
        )
