"""Tiny dataset trees in the UP-COUNT and DroneCrowd layouts, written by the tests themselves."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import cv2
import numpy as np
import scipy.io


def frame(width: int = 64, height: int = 48, seed: int = 0) -> np.ndarray:
    """A dark RGB frame with a little texture."""
    rng = np.random.default_rng(seed)
    return rng.integers(0, 40, (height, width, 3), dtype=np.uint8)


def write_jpeg(path: Path, image: np.ndarray, quality: int = 95) -> Path:
    """Write an RGB image as JPEG."""
    path.parent.mkdir(parents=True, exist_ok=True)
    ok, data = cv2.imencode(
        ".jpg", cv2.cvtColor(image, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, quality]
    )
    assert ok
    path.write_bytes(data.tobytes())
    return path


def write_upcount(
    root: Path,
    splits: Mapping[str, Mapping[str, Sequence[Sequence[Sequence[float]]]]],
    size: tuple[int, int] = (64, 48),
    altitude: float = 61.5,
) -> Path:
    """Write ``root`` in the UP-COUNT layout.

    ``splits``: {split: {sequence: [points of frame 0, points of frame 1, ...]}}; a frame's
    points are rows (x, y); an empty list gives an empty label file.
    """
    for split, sequences in splits.items():
        (root / f"{split}.txt").parent.mkdir(parents=True, exist_ok=True)
        (root / f"{split}.txt").write_text("".join(f"{s}\n" for s in sequences))
        for seq_index, (sequence, frames) in enumerate(sequences.items()):
            for frame_index, points in enumerate(frames):
                stem = f"{sequence}__{frame_index:04d}__{altitude + seq_index:.1f}"
                write_jpeg(
                    root / "images" / sequence / f"{stem}.jpg", frame(*size, seed=frame_index)
                )
                label = root / "labels" / sequence / f"{stem}.txt"
                label.parent.mkdir(parents=True, exist_ok=True)
                label.write_text("".join(f"{x} {y}\n" for x, y in points))
    return root


def mat_plain(points: np.ndarray) -> dict:
    """``image_info`` as an N x 2 array."""
    return {"image_info": np.asarray(points, dtype=np.float64).reshape(-1, 2)}


def mat_empty(points: np.ndarray | None = None) -> dict:
    """``image_info`` as an empty array."""
    return {"image_info": np.zeros((0, 0))}


def mat_struct(points: np.ndarray) -> dict:
    """``image_info`` as the struct whose points are ``image_info[0,0][0,0][0][:, :2]``."""
    inner = np.zeros((1, 1), dtype=[("location", "O"), ("number", "O")])
    inner[0, 0]["location"] = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    inner[0, 0]["number"] = np.array([[len(points)]], dtype=np.float64)
    outer = np.empty((1, 1), dtype=object)
    outer[0, 0] = inner
    return {"image_info": outer}


def write_dronecrowd(
    root: Path,
    folders: Mapping[str, Mapping[int, int]],
    size: tuple[int, int] = (64, 48),
    points_per_frame: int = 3,
) -> Path:
    """Write ``root`` in the DroneCrowd layout: {folder: {clip: n_frames}}; .mat shapes rotate
    through plain, struct and empty."""
    makers = (mat_plain, mat_struct, mat_empty)
    rng = np.random.default_rng(0)
    count = 0
    for folder, clips in folders.items():
        for clip, n_frames in clips.items():
            for f in range(1, n_frames + 1):
                stem = f"img{clip:03d}{f:03d}"
                write_jpeg(root / f"{folder}_data" / "images" / f"{stem}.jpg", frame(*size, seed=f))
                points = rng.uniform(0, [size[0] - 1, size[1] - 1], (points_per_frame, 2))
                gt = root / f"{folder}_data" / "ground_truth" / f"GT_{stem}.mat"
                gt.parent.mkdir(parents=True, exist_ok=True)
                scipy.io.savemat(str(gt), makers[count % 3](points))
                count += 1
    return root


def write_points_csv(
    root: Path,
    frames: Mapping[str, Sequence[Sequence[float]]],
    splits: Mapping[str, str] | None = None,
    size: tuple[int, int] = (64, 48),
    images: Sequence[str] | None = None,
) -> Path:
    """Write ``root`` in the folder + CSV layout: ``frames`` {image name: points}; an image
    without points gets one ``name,,`` row. ``splits`` {name: split} adds the split column;
    ``images`` (default: the names of ``frames``) are the JPEGs written under ``images/``."""
    header = "image,x,y,split\n" if splits is not None else "image,x,y\n"
    tail = (lambda name: f",{splits[name]}") if splits is not None else (lambda name: "")
    rows = []
    for name, points in frames.items():
        rows += [f"{name},{x},{y}{tail(name)}\n" for x, y in points] or [f"{name},,{tail(name)}\n"]
    root.mkdir(parents=True, exist_ok=True)
    (root / "points.csv").write_text(header + "".join(rows))
    for index, name in enumerate(frames if images is None else images):
        write_jpeg(root / "images" / name, frame(*size, seed=index))
    return root
