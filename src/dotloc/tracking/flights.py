"""Write synthetic flights in the MOTChallenge layout of UP-COUNT-TRACK (:mod:`dotloc.tracking.mot`).

:mod:`dotloc.data.synthetic.flights` plans and renders a flight (one synthetic sequence flown
for many frames, every head point with its person's id); this module writes it::

    <root>/<seq>/seqinfo.ini        [Sequence] name, seqLength, imDir, frameRate, imWidth,
                                    imHeight, imExt, altitude (m), pxPerMetre (the camera's
                                    ground pixels per metre at that altitude)
    <root>/<seq>/gt/gt.txt          frame, id, left, top, 20, 20, 1, -1, -1, -1 (1-based frames
                                    and ids; the 20 x 20 box is centred on the head point)
    <root>/<seq>/img1/000001.jpg    the frames (RGB written as JPEG)

through :func:`~dotloc.tracking.mot.write_gt_sequence`, the one MOT writer. ``pxPerMetre`` is
:func:`~dotloc.data.synthetic.camera.camera_px_per_metre` (the DJI Mini 2 of
:mod:`dotloc.video.camera`) at the flight's altitude.

    python -m dotloc.tracking.flights --root data/flights --n 4 --frames 120

(``python -m dotloc.data.synthetic.flights`` runs the same.)
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import cv2
import numpy as np

from dotloc.data.synthetic.camera import camera_px_per_metre
from dotloc.data.synthetic.config import SyntheticConfig
from dotloc.data.synthetic.flights import FRAME_RATE, flight_config, frame_rows, render_flight
from dotloc.data.synthetic.sequence import plan_sequences
from dotloc.errors import DataError
from dotloc.tracking.mot import BOX_SIZE, TrackSet, write_gt_sequence


def write_flight(
    root: str | os.PathLike,
    config: SyntheticConfig,
    index: int,
    n_frames: int,
    jpeg_quality: int = 92,
    write_images: bool = True,
) -> Path:
    """Render flight ``index`` and write it in the MOTChallenge layout; returns ``<root>/<seq>``."""
    root = Path(root)
    rows, size, name, altitude = [], None, None, None
    for frame in render_flight(config, index, n_frames):
        if name is None:
            name, altitude = frame.sequence, frame.altitude
            if write_images:
                (root / name / "img1").mkdir(parents=True, exist_ok=True)
        size = (frame.image.shape[1], frame.image.shape[0])
        rows.append(frame_rows(frame))
        if write_images:
            path = root / name / "img1" / f"{frame.frame:06d}.jpg"
            ok = cv2.imwrite(
                str(path),
                cv2.cvtColor(frame.image, cv2.COLOR_RGB2BGR),
                [cv2.IMWRITE_JPEG_QUALITY, int(jpeg_quality)],
            )
            if not ok:
                raise DataError(f"{path}: OpenCV could not write the frame.")
    assert name is not None and size is not None and altitude is not None
    tracks = TrackSet(name, int(n_frames), np.concatenate(rows) if rows else np.zeros((0, 5)))
    return write_gt_sequence(
        root,
        tracks,
        BOX_SIZE,
        imDir="img1",
        frameRate=FRAME_RATE,
        imWidth=size[0],
        imHeight=size[1],
        imExt=".jpg",
        altitude=f"{altitude:.1f}",
        pxPerMetre=f"{camera_px_per_metre(altitude):.4f}",
    )


def write_flights(
    root: str | os.PathLike,
    config: SyntheticConfig,
    n_frames: int,
    indices: list[int] | None = None,
    write_images: bool = True,
) -> list[Path]:
    """Write every test-split flight of ``config`` (or the given 1-based ``indices``)."""
    plans = plan_sequences(config)
    if indices is None:
        indices = [p.index for p in plans if p.split == "test"]
    return [write_flight(root, config, i, n_frames, write_images=write_images) for i in indices]


def main(argv: list[str] | None = None) -> None:
    """Command line: write synthetic flights."""
    parser = argparse.ArgumentParser(description="Write synthetic flights (MOTChallenge layout).")
    parser.add_argument("--root", required=True, help="output folder (<root>/<seq>/...)")
    parser.add_argument("--n", type=int, default=4, help="number of flights")
    parser.add_argument("--frames", type=int, default=120, help="frames per flight (1 fps)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--preset", default="small")
    parser.add_argument("--count-median", type=float, default=20.0)
    args = parser.parse_args(argv)
    config = flight_config(args.n, args.seed, args.preset, count_median=args.count_median)
    for path in write_flights(args.root, config, args.frames):
        print(path)


if __name__ == "__main__":
    main()
