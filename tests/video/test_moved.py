"""Tracking has one home: the old paths under dotloc.video forward there, with a warning."""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

from dotloc import tracking
from dotloc.tracking import camera_motion, tracker, video_counter

SRC = Path(__file__).resolve().parents[2] / "src" / "dotloc"


def test_the_tracker_module_of_video_is_gone():
    assert not (SRC / "video" / "tracking.py").exists()
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("dotloc.video.tracking")


@pytest.mark.parametrize(
    ("name", "home"),
    [
        ("Tracker", tracker),
        ("Track", tracker),
        ("CameraMotionEstimator", camera_motion),
        ("VideoCounter", video_counter),
    ],
)
def test_old_names_of_dotloc_video_forward_with_a_warning(name, home):
    video = importlib.import_module("dotloc.video")
    with pytest.warns(DeprecationWarning, match=f"{home.__name__}.{name}"):
        assert getattr(video, name) is getattr(home, name)
    with pytest.raises(AttributeError, match="no attribute 'Nothing'"):
        video.Nothing  # noqa: B018


def test_old_module_paths_forward():
    with pytest.warns(DeprecationWarning):
        from dotloc.video.camera_motion import apply_affine
    assert apply_affine is camera_motion.apply_affine
    with pytest.warns(DeprecationWarning):
        from dotloc.tracking.track_task import run_track
    from dotloc.track.track_task import run_track as new

    assert run_track is new
    from dotloc.data.synthetic.flights import write_flights  # the writer moved up, no warning

    assert write_flights is importlib.import_module("dotloc.tracking.flights").write_flights
    assert tracking.Tracker is tracker.Tracker
