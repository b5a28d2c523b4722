"""The tracks video: people cross the centre line in both directions at known frames."""

from __future__ import annotations

import csv

import cv2
import numpy as np
import pytest

from dotloc.data.synthetic import count_line_crossings, render_video, write_video
from dotloc.errors import ConfigError


@pytest.fixture(scope="module")
def video():
    return render_video(n_frames=30, n_crossing=6, n_background=6, seed=1)


def test_tracks_cross_the_line_exactly_as_scheduled(video):
    assert video.line_y == pytest.approx(143.5)
    found = count_line_crossings(video.tracks, video.line_y)
    assert found == video.crossings
    assert len(found) == 6
    assert {c.direction for c in found} == {1, -1}
    assert sorted(c.id for c in found) == list(range(6))
    for c in found:  # seen just before and after, on the two sides
        rows = video.tracks[video.tracks[:, 1] == c.id]
        before = rows[rows[:, 0] == c.frame - 1, 3][0]
        after = rows[rows[:, 0] == c.frame, 3][0]
        assert np.sign(after - video.line_y) == c.direction == -np.sign(before - video.line_y)


def test_the_camera_moves_and_points_stay_inside(video):
    assert len(video.frames) == 30 and video.size == (512, 288)
    w, h = video.size
    assert (video.tracks[:, 2] >= 0).all() and (video.tracks[:, 2] <= w - 1).all()
    assert (video.tracks[:, 3] >= 0).all() and (video.tracks[:, 3] <= h - 1).all()
    standing = 6  # the first background person stands still on the ground
    rows = video.tracks[video.tracks[:, 1] == standing]
    assert len(rows) >= 2
    drift = np.hypot(*(rows[-1, 2:] - rows[0, 2:])) / (rows[-1, 0] - rows[0, 0])
    assert drift > 0.5  # pixels per frame: the view moves over the ground
    assert video.points(0).shape[1] == 2


def test_a_counter_on_other_lines_finds_other_crossings():
    tracks = np.array([[0, 1, 5.0, 9.0], [1, 1, 5.0, 11.0], [2, 1, 5.0, 9.5], [4, 1, 5.0, 20.0]])
    found = count_line_crossings(tracks, 10.0)
    assert [(c.id, c.frame, c.direction) for c in found] == [
        (1, 1, 1),
        (1, 2, -1),
    ]  # frame 4 follows a gap


def test_write_video_gives_an_mp4_and_the_tracks_csv(video, tmp_path):
    mp4, tracks_csv, crossings_csv = write_video(video, tmp_path / "crossing.mp4")
    capture = cv2.VideoCapture(str(mp4))
    n = 0
    while True:
        ok, frame = capture.read()
        if not ok:
            break
        assert frame.shape == (288, 512, 3)
        n += 1
    assert n == 30
    with open(tracks_csv) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(video.tracks)
    assert float(rows[0]["x"]) == pytest.approx(video.tracks[0, 2], abs=0.005)
    with open(crossings_csv) as f:
        crossings = list(csv.DictReader(f))
    assert [int(r["direction"]) for r in crossings] == [c.direction for c in video.crossings]


def test_bad_video_options_name_the_option():
    with pytest.raises(ConfigError, match="'n_frames'"):
        render_video(n_frames=3)
    with pytest.raises(ConfigError, match="'preset'"):
        render_video(preset="8k")
