"""Label files: UP-COUNT rows and DroneCrowd .mat shapes, errors naming file and line, clipping."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.io

from dotloc.data.labels import clip_points, read_mat_points, read_points
from dotloc.errors import DataError
from tests.data.trees import mat_empty, mat_plain, mat_struct


def test_rows_commas_blank_lines(tmp_path: Path) -> None:
    path = tmp_path / "a.txt"
    path.write_text("1 2\n\n3.5,4.25\n  10\t20  \n")
    points = read_points(path)
    assert points.dtype == np.float32
    np.testing.assert_array_equal(points, [[1, 2], [3.5, 4.25], [10, 20]])


def test_empty_file_is_no_people(tmp_path: Path) -> None:
    path = tmp_path / "a.txt"
    path.write_text("")
    assert read_points(path).shape == (0, 2)


@pytest.mark.parametrize(
    "text, line",
    [
        ("1 2\n3\n", 2),
        ("1 2\n3 4 5\n", 2),
        ("1 2\n\nx y\n", 3),
        ("nan 2\n", 1),
        ("1 2\n3 inf\n", 2),
    ],
)
def test_malformed_row_names_file_and_line(tmp_path: Path, text: str, line: int) -> None:
    path = tmp_path / "bad.txt"
    path.write_text(text)
    with pytest.raises(DataError, match=rf"bad.txt, line {line}:"):
        read_points(path)


def test_missing_label_file(tmp_path: Path) -> None:
    with pytest.raises(DataError, match=r"label file not found.*gone.txt"):
        read_points(tmp_path / "gone.txt")


@pytest.mark.parametrize("maker", [mat_plain, mat_struct])
def test_mat_shapes(tmp_path: Path, maker) -> None:
    points = np.array([[1.5, 2.0], [30.0, 40.0]])
    scipy.io.savemat(str(tmp_path / "a.mat"), maker(points))
    np.testing.assert_allclose(read_mat_points(tmp_path / "a.mat"), points)


def test_mat_empty_forms(tmp_path: Path) -> None:
    scipy.io.savemat(str(tmp_path / "e.mat"), mat_empty())
    assert read_mat_points(tmp_path / "e.mat").shape == (0, 2)
    scipy.io.savemat(str(tmp_path / "s.mat"), mat_struct(np.zeros((0, 2))))
    assert read_mat_points(tmp_path / "s.mat").shape == (0, 2)


def test_mat_unexpected_structure(tmp_path: Path) -> None:
    scipy.io.savemat(str(tmp_path / "three.mat"), {"image_info": np.ones((4, 3))})
    with pytest.raises(DataError, match=r"three.mat: 'image_info' has an unexpected structure"):
        read_mat_points(tmp_path / "three.mat")
    cell = np.empty((1, 1), dtype=object)
    cell[0, 0] = "text"
    scipy.io.savemat(str(tmp_path / "cell.mat"), {"image_info": cell})
    with pytest.raises(DataError, match=r"cell.mat: 'image_info' has an unexpected structure"):
        read_mat_points(tmp_path / "cell.mat")
    scipy.io.savemat(str(tmp_path / "other.mat"), {"points": np.ones((2, 2))})
    with pytest.raises(
        DataError, match=r"other.mat: no variable 'image_info' \(found \['points'\]\)"
    ):
        read_mat_points(tmp_path / "other.mat")
    scipy.io.savemat(str(tmp_path / "full.mat"), mat_plain(np.ones((500, 2))))
    (tmp_path / "cut.mat").write_bytes((tmp_path / "full.mat").read_bytes()[:300])
    with pytest.raises(DataError, match=r"cannot read MAT file .*cut.mat"):
        read_mat_points(tmp_path / "cut.mat")
    (tmp_path / "junk.mat").write_bytes(b"not a mat file at all")
    with pytest.raises(DataError, match=r"cannot read MAT file .*junk.mat"):
        read_mat_points(tmp_path / "junk.mat")


def test_mat_non_finite(tmp_path: Path) -> None:
    scipy.io.savemat(str(tmp_path / "n.mat"), mat_plain(np.array([[1, 2], [np.nan, 3]])))
    with pytest.raises(DataError, match=r"n.mat: point 1 of 'image_info' is not finite"):
        read_mat_points(tmp_path / "n.mat")


def test_clip_points_counts_and_distance() -> None:
    points = np.array([[-1.5, 3], [10, 47.5], [63, 47], [5, 5]], dtype=np.float32)
    clipped, outside, farthest = clip_points(points, 64, 48)
    np.testing.assert_array_equal(clipped, [[0, 3], [10, 47], [63, 47], [5, 5]])
    assert outside == 2 and farthest == pytest.approx(1.5)
    assert clip_points(np.zeros((0, 2), np.float32), 64, 48)[1:] == (0, 0.0)
