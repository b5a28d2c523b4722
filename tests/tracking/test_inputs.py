"""src/track.py's inputs go through the resolver src/predict.py uses: frames folders, glob
patterns and single images; MOTChallenge folders first; clear errors for the rest."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from dotloc.errors import DataError
from dotloc.tracking.run import open_sequences


def _frames(folder: Path, n: int, suffix: str = ".jpg") -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for k in range(n):
        path = folder / f"{k:04d}{suffix}"
        cv2.imwrite(str(path), np.full((24, 32, 3), 10 * k, np.uint8))
        paths.append(path)
    return paths


def test_folder_pattern_and_one_image(tmp_path: Path) -> None:
    _frames(tmp_path / "flight", 3)
    _frames(tmp_path / "flight", 2, suffix=".webp")  # the shared suffix list knows WebP
    (seq,) = open_sequences(tmp_path / "flight")
    assert seq.name == "flight" and seq.length == 5 and seq.size == (32, 24)
    (glob_seq,) = open_sequences(str(tmp_path / "flight" / "*.jpg"))
    assert glob_seq.length == 3
    (one,) = open_sequences(tmp_path / "flight" / "0001.jpg")
    assert one.length == 1
    frames = list(seq.frames())
    assert len(frames) == 5 and frames[0].shape == (24, 32, 3)


def test_mot_layout_comes_first_and_errors_name_the_input(tmp_path: Path) -> None:
    _frames(tmp_path / "seq" / "img1", 2)
    (seq,) = open_sequences(tmp_path / "seq")
    assert seq.name == "seq" and seq.length == 2
    (tmp_path / "empty").mkdir()
    with pytest.raises(DataError, match=r"empty: no frames: expected a video"):
        open_sequences(tmp_path / "empty")
    with pytest.raises(DataError, match=r"does not exist"):
        open_sequences(tmp_path / "missing")
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(DataError, match=r"unsupported file extension '.txt'"):
        open_sequences(tmp_path / "notes.txt")
