"""Synthetic flights with tracking ground truth, in the MOTChallenge layout of UP-COUNT-TRACK.

A flight is one synthetic sequence (:class:`~dotloc.data.synthetic.sequence.SequenceRenderer`)
rendered for many frames: the drone flies its path over the world, people walk or stand, enter
and leave the view as it moves, and disappear under occluders (tree crowns, roofs) and come
back with the same identity. Every frame's head points carry the person's id, so the flight is
written as::

    <root>/<seq>/seqinfo.ini        [Sequence] name, imDir, frameRate, seqLength, imWidth,
                                    imHeight, imExt, altitude (m), pxPerMetre (ground pixels
                                    per metre at that altitude)
    <root>/<seq>/gt/gt.txt          frame, id, left, top, 20, 20, 1, -1, -1, -1 (1-based frames
                                    and ids; the 20 x 20 box is centred on the head point)
    <root>/<seq>/img1/000001.jpg    the frames (RGB written as JPEG)

which :func:`dotloc.tracking.mot.read_gt_root`, ``src/eval_tracks.py gt=<root>`` and
``src/track.py input=<root>/<seq>`` read.

This module plans and renders flights. Their writer, :func:`~dotloc.tracking.flights.write_flights`,
sits with the MOT files in :mod:`dotloc.tracking.flights` (tracking reads datasets, so the
generator imports nothing of tracking); ``write_flight``, ``write_flights`` and ``main`` asked
of this module are forwarded there. Like UP-COUNT and the renderer, a flight has one frame
per second (people move a few metres between frames, tens of pixels): a hard setting for a
tracker, harder than UP-COUNT-TRACK's (about 5 px per frame at 4K).

    python -m dotloc.data.synthetic.flights --root data/flights --n 4 --frames 120

``pxPerMetre`` is the camera's ground scale at the flight's altitude
(:func:`~dotloc.data.synthetic.camera.camera_px_per_metre`, the one DJI Mini 2 model).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

from dotloc.data.synthetic.config import SyntheticConfig
from dotloc.data.synthetic.sequence import Frame, flight_renderer
from dotloc.errors import ConfigError

FRAME_RATE = 1
#: Names of the flight writer, forwarded to :mod:`dotloc.tracking.flights`.
WRITER_NAMES = ("write_flight", "write_flights", "main")


def flight_config(
    n_flights: int = 4,
    seed: int = 0,
    preset: str = "small",
    image_size: tuple[int, int] | None = None,
    altitude_range: tuple[float, float] = (60.0, 101.0),
    count_median: float = 20.0,
) -> SyntheticConfig:
    """A synthetic config whose test split holds ``n_flights`` sequences (the flights)."""
    if n_flights < 1:
        raise ConfigError(f"flights: n_flights must be >= 1, got {n_flights}.")
    return SyntheticConfig(
        preset=preset,
        image_size=image_size,
        n_train_sequences=0,
        n_val_sequences=0,
        n_test_sequences=int(n_flights),
        seed=int(seed),
        altitude_range=tuple(altitude_range),
        count_median=float(count_median),
        empty_sequence_fraction=0.0,
    )


def render_flight(config: SyntheticConfig, index: int, n_frames: int) -> Iterator[Frame]:
    """Frames of sequence ``index`` (1-based) of ``config``, flown for ``n_frames`` frames."""
    renderer = flight_renderer(config, index, n_frames)
    for t in range(renderer.plan.n_frames):
        yield renderer.render(t)


def frame_rows(frame: Frame) -> np.ndarray:
    """Rows (frame, id, x, y, 1) of one rendered frame: 1-based frame and person ids."""
    n = len(frame.points)
    return np.column_stack(
        [
            np.full(n, frame.frame, float),
            np.asarray(frame.ids, float) + 1.0,
            np.asarray(frame.points, float).reshape(n, 2),
            np.ones(n),
        ]
    )


def __getattr__(name: str) -> Any:
    if name not in WRITER_NAMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from dotloc.tracking import flights  # the writer sits above: tracking reads datasets

    return getattr(flights, name)


if __name__ == "__main__":
    __getattr__("main")()
