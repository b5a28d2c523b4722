"""A synthetic video whose people walk on known tracks across the horizontal centre line.

For testing a line-crossing counter (the paper's people-counting application counts a person
once, when their point crosses a horizontal line at the image centre) against exact truth.

The camera moves at constant velocity (drift in x and y) with a fixed yaw, so every person's
image trajectory is a straight line in time and each crossing happens at a scheduled time:
crosser ``k`` is on the line at time ``t_k - 0.5``, i.e. between frames ``t_k - 1`` and ``t_k``,
moving down (+1, y increasing) or up (-1). Other people stand, or walk parallel to the line,
chosen so that they never cross it. The truth is the schedule; ``count_line_crossings`` on the
rendered tracks must reproduce it exactly.

Tracks hold one row (frame, id, x, y) per person per frame in which the head centre is inside the
frame, in view pixels. Frames are RGB uint8 in memory; ``write_video`` writes an mp4 (``mp4v``,
BGR as OpenCV wants) plus CSVs of the tracks and the crossings.
"""

from __future__ import annotations

import csv
import itertools
import math
import os
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from dotloc.data.synthetic.camera import CameraPose, pixels_per_metre, view_to_world
from dotloc.data.synthetic.config import PRESETS
from dotloc.data.synthetic.crowd import Crowd, sample_looks
from dotloc.data.synthetic.sensor import apply_sensor, sample_style
from dotloc.data.synthetic.sequence import render_people
from dotloc.data.synthetic.world import build_world
from dotloc.errors import ConfigError, DotlocError


@dataclass(frozen=True)
class Crossing:
    """Person ``id`` is across the line from frame ``frame`` on; ``direction`` +1 = down."""

    id: int
    frame: int
    direction: int


@dataclass
class SyntheticVideo:
    """Frames (RGB uint8), tracks (M, 4) float rows (frame, id, x, y), scheduled crossings."""

    frames: list[np.ndarray]
    tracks: np.ndarray
    crossings: list[Crossing]
    line_y: float
    fps: float
    altitude: float

    @property
    def size(self) -> tuple[int, int]:
        """Frame size (width, height)."""
        return self.frames[0].shape[1], self.frames[0].shape[0]

    def points(self, frame: int) -> np.ndarray:
        """Head points (N, 2) of frame ``frame`` (0-based)."""
        rows = self.tracks[self.tracks[:, 0] == frame]
        return rows[:, 2:4].copy()


def count_line_crossings(tracks: np.ndarray, line_y: float) -> list[Crossing]:
    """Crossings of ``y = line_y`` read off tracks (rows frame, id, x, y), frame to next frame.

    A person crosses at frame t when they are seen in frames t-1 and t on different sides
    (side: ``y >= line_y``). Sorted by (frame, id).
    """
    out = []
    tracks = np.asarray(tracks, np.float64).reshape(-1, 4)
    for pid in np.unique(tracks[:, 1]).astype(int):
        rows = tracks[tracks[:, 1] == pid]
        rows = rows[np.argsort(rows[:, 0])]
        for a, b in itertools.pairwise(rows):
            if b[0] != a[0] + 1:
                continue
            before, after = a[3] >= line_y, b[3] >= line_y
            if before != after:
                out.append(Crossing(int(pid), int(b[0]), 1 if after else -1))
    return sorted(out, key=lambda c: (c.frame, c.id))


def render_video(
    n_frames: int = 60,
    preset: str = "small",
    altitude: float = 50.0,
    n_crossing: int = 12,
    n_background: int = 12,
    fps: float = 10.0,
    seed: int = 0,
    noise: bool = True,
) -> SyntheticVideo:
    """Render a video of people crossing the centre line in both directions under a moving camera.

    Crossers alternate down/up and cross at distinct times spread over the video; walking speed
    is about 1.3 m/s, the camera drifts at about 0.4 m/s (its y drift is far below walking speed,
    so a crosser's image direction is its walking direction).
    """
    if preset not in PRESETS:
        raise ConfigError(
            f"render_video option 'preset': got {preset!r}; choose one of {sorted(PRESETS)}"
        )
    if n_frames < 12:
        raise ConfigError(
            f"render_video option 'n_frames': need at least 12 frames, got {n_frames}"
        )
    if not 5 <= altitude <= 500:
        raise ConfigError(
            f"render_video option 'altitude': must be in 5..500 metres, got {altitude}"
        )
    if n_crossing < 0 or n_background < 0:
        raise ConfigError("render_video options 'n_crossing' and 'n_background' must be >= 0")
    if fps <= 0:
        raise ConfigError(f"render_video option 'fps': must be > 0, got {fps}")
    rng = np.random.default_rng([seed, 7919])
    view = PRESETS[preset]
    w, h = view
    line_y = (h - 1) / 2.0
    ppm = pixels_per_metre(altitude)
    step = ppm / fps  # pixels per frame at 1 m/s
    yaw = rng.uniform(0, 2 * math.pi)
    cam_v = (
        np.array(
            [
                rng.uniform(0.25, 0.45) * rng.choice([-1, 1]),
                rng.uniform(0.05, 0.12) * rng.choice([-1, 1]),
            ]
        )
        * step
    )
    pad = 4.0 * ppm
    travel = np.abs(cam_v) * (n_frames - 1)
    diagonal = math.hypot(w, h)
    world_size = (int(diagonal + travel[0] + 2 * pad), int(diagonal + travel[1] + 2 * pad))
    c0 = np.array(world_size, np.float64) / 2 - cam_v_world(cam_v, yaw) * (n_frames - 1) / 2
    world = build_world(
        rng, world_size, ppm, kind=str(rng.choice(["plaza", "park", "street"])), flat=True
    )

    # head trajectories in the image: u(t) = u0 + v t (camera drift included in v)
    u0, v, schedule = [], [], []
    times = np.linspace(4, n_frames - 4, max(n_crossing, 1)).round().astype(int)[:n_crossing]
    for k, t_k in enumerate(times):
        direction = 1 if k % 2 == 0 else -1
        vy = direction * rng.uniform(1.1, 1.5) * step
        vx = rng.uniform(-0.3, 0.3) * step
        t_cross = t_k - 0.5  # on the line halfway between frames t_k - 1 and t_k
        u0.append([rng.uniform(0.15, 0.85) * (w - 1) - vx * t_cross, line_y - vy * t_cross])
        v.append([vx, vy])
        schedule.append(Crossing(k, int(t_k), direction))
    for j in range(n_background):
        if j % 2 == 0:  # standing: drifts with minus the camera's velocity
            vel = -cam_v
        else:  # walking parallel to the line
            vel = np.array([rng.choice([-1, 1]) * rng.uniform(0.9, 1.5) * step, 0.0])
        for _ in range(100):  # a start whose whole track stays on one side of the line
            y_start = rng.uniform(0.05, 0.95) * (h - 1)
            ys = y_start + vel[1] * np.array([0.0, n_frames - 1.0])
            if ys.min() > line_y + 0.06 * h or ys.max() < line_y - 0.06 * h:
                break
        else:
            y_start = -0.5 * h  # out of sight
        u0.append([rng.uniform(-0.2, 1.2) * (w - 1), y_start])
        v.append(list(vel))
    u0, v = np.array(u0, np.float64).reshape(-1, 2), np.array(v, np.float64).reshape(-1, 2)
    total = len(u0)
    looks = sample_looks(rng, total, ppm)
    # into the world: X(t) = c(t) + R (u(t) - centre), linear in t; bodies sit behind the heads
    rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    centre = np.array([(w - 1) / 2, (h - 1) / 2])
    vel_world = (v + cam_v) @ rot.T
    standing = np.hypot(*(v + cam_v).T) < 0.3 * step
    heading = np.where(
        standing, rng.uniform(0, 2 * math.pi, total), np.arctan2(vel_world[:, 1], vel_world[:, 0])
    )
    view_heading = heading - yaw
    body_u0 = (
        u0
        - np.stack([np.cos(view_heading), np.sin(view_heading)], 1)
        * (0.1 * looks["depth"])[:, None]
    )
    pos0 = c0 + (body_u0 - centre) @ rot.T
    crowd = Crowd(
        pos0=pos0,
        vel=vel_world,
        sway=np.zeros((n_frames, total, 2)),
        heading=heading,
        moving=~standing,
        **looks,
    )
    style = sample_style(rng)
    frames, rows = [], []
    for t in range(n_frames):
        c = c0 + cam_v_world(cam_v, yaw) * t
        pose = CameraPose(float(c[0]), float(c[1]), yaw)
        base = cv2.warpAffine(
            world.image,
            view_to_world(pose, view),
            view,
            flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
            borderMode=cv2.BORDER_REFLECT,
        )
        occluded = np.zeros((h, w), np.uint8)
        image, points, pids, _ = render_people(
            base, occluded, crowd, crowd.positions(t), pose, world, view, t
        )
        frame_rng = np.random.default_rng([seed, 7919, 2, t])
        frames.append(
            apply_sensor(image, style, frame_rng, photometric=True, blur=True, noise=noise)
        )
        rows.extend((t, int(pid), float(x), float(y)) for pid, (x, y) in zip(pids, points))
    tracks = np.array(rows, np.float64).reshape(-1, 4)
    return SyntheticVideo(frames, tracks, schedule, line_y, float(fps), float(altitude))


def cam_v_world(cam_v: np.ndarray, yaw: float) -> np.ndarray:
    """The camera's velocity in world axes, from its velocity in view axes."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * cam_v[0] - s * cam_v[1], s * cam_v[0] + c * cam_v[1]])


def write_video(video: SyntheticVideo, path: str | os.PathLike) -> tuple[Path, Path, Path]:
    """Write ``<path>.mp4`` (mp4v), ``<stem>_tracks.csv`` and ``<stem>_crossings.csv``."""
    path = Path(path).with_suffix(".mp4")
    path.parent.mkdir(parents=True, exist_ok=True)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), video.fps, video.size)
    if not writer.isOpened():
        raise DotlocError(
            f"{path}: OpenCV cannot open an mp4v video writer here; "
            "check the folder and the OpenCV build"
        )
    try:
        for frame in video.frames:
            writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
    finally:
        writer.release()
    tracks_path = path.with_name(path.stem + "_tracks.csv")
    with open(tracks_path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["frame", "id", "x", "y"])
        for t, pid, x, y in video.tracks:
            out.writerow([int(t), int(pid), f"{x:.2f}", f"{y:.2f}"])
    crossings_path = path.with_name(path.stem + "_crossings.csv")
    with open(crossings_path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["id", "frame", "direction", "line_y"])
        for c in video.crossings:
            out.writerow([c.id, c.frame, c.direction, f"{video.line_y:.2f}"])
    return path, tracks_path, crossings_path
