"""test_frames.npz: frames written and read back give the same evaluation."""

from __future__ import annotations

import numpy as np
import pytest

from dotloc.errors import DataError
from dotloc.evaluation.frames import Frame
from dotloc.evaluation.frames_file import read_frames, write_frames
from dotloc.evaluation.lap import evaluate_lap


def test_round_trip(tmp_path) -> None:
    frames = [
        Frame("0007", 12, np.array([[10.5, 20.25], [30.0, 40.0]]), np.array([[11.0, 20.0, 0.9]]), image_size=(64, 48)),
        Frame(3, "b", np.zeros((0, 2)), np.array([[5.0, 5.0, 0.1], [6.0, 6.0, 0.2]])),
        Frame(3, "c", np.array([[1.0, 2.0]]), np.zeros((0, 3))),
    ]
    back = read_frames(write_frames(tmp_path / "r" / "test_frames.npz", frames))
    assert [(f.sequence, f.frame, f.image_size) for f in back] == [("0007", 12, (64, 48)), (3, "b", None), (3, "c", None)]
    for a, b in zip(frames, back, strict=True):
        np.testing.assert_array_equal(a.gt, b.gt)
        np.testing.assert_array_equal(a.pred, b.pred)
    assert evaluate_lap(back).lmap == evaluate_lap(frames).lmap
    assert not list((tmp_path / "r").glob("*.tmp*"))


def test_not_a_frames_file(tmp_path) -> None:
    bad = tmp_path / "x.npz"
    bad.write_text("hello")
    with pytest.raises(DataError, match="x.npz"):
        read_frames(bad)
    np.savez(tmp_path / "y.npz", a=np.zeros(1))
    with pytest.raises(DataError, match="missing"):
        read_frames(tmp_path / "y.npz")
