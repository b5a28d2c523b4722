"""Telling inputs apart: an image, a folder, a glob, a video; and the errors for bad ones."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dotloc.data.sources import duplicate_stems, resolve_input
from dotloc.errors import DataError

from .helpers import write_rgb


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    image = np.zeros((8, 12, 3), np.uint8)
    write_rgb(tmp_path / "imgs" / "b.png", image)
    write_rgb(tmp_path / "imgs" / "a.jpg", image)
    write_rgb(tmp_path / "imgs" / "seq2" / "c.png", image)
    (tmp_path / "imgs" / "notes.txt").write_text("not an image")
    return tmp_path


def test_a_folder_is_searched_recursively_and_named_relative_to_it(tree: Path) -> None:
    source = resolve_input(tree / "imgs")
    assert source.kind == "images"
    assert source.names == ["a.jpg", "b.png", "seq2/c.png"]
    assert source.output_stems == ["a", "b", "c"]


def test_a_single_image_a_glob_and_a_video(tree: Path) -> None:
    one = resolve_input(tree / "imgs" / "b.png")
    assert (one.kind, one.names) == ("images", ["b.png"])
    pattern = resolve_input(str(tree / "imgs" / "**" / "*.png"))
    assert pattern.names == ["b.png", "seq2/c.png"]
    (tree / "clip.MP4").write_bytes(b"")
    video = resolve_input(tree / "clip.MP4")
    assert video.kind == "video" and video.files == (tree / "clip.MP4",)


def test_repeated_stems_get_their_folders_as_output_stems(tree: Path) -> None:
    write_rgb(tree / "imgs" / "seq2" / "a.png", np.zeros((4, 4, 3), np.uint8))
    source = resolve_input(tree / "imgs")
    assert duplicate_stems(source.files) == ["a"]
    assert source.output_stems == ["a", "b", "seq2/a", "seq2/c"]


def test_bad_inputs_raise_data_errors_naming_the_path(tree: Path) -> None:
    with pytest.raises(DataError, match="nowhere.* does not exist"):
        resolve_input(tree / "nowhere")
    with pytest.raises(DataError, match=r"notes\.txt.*unsupported file extension '\.txt'"):
        resolve_input(tree / "imgs" / "notes.txt")
    (tree / "empty").mkdir()
    with pytest.raises(DataError, match="no images found at .*empty"):
        resolve_input(tree / "empty")
    with pytest.raises(DataError, match=r"no images found at .*\*\.webp"):
        resolve_input(str(tree / "imgs" / "*.webp"))
    (tree / "videos").mkdir()
    (tree / "videos" / "flight.mov").write_bytes(b"")
    with pytest.raises(DataError, match="video.*flight.mov.*one video at a time"):
        resolve_input(tree / "videos")
    with pytest.raises(DataError, match="matches 1 video"):
        resolve_input(str(tree / "videos" / "*"))
