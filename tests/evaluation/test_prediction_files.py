"""Prediction files (<stem>_loc.txt), label files, toolkit .mat ground truth, loading frames."""

from __future__ import annotations

import string
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.io
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dotloc.errors import ConfigError, DataError
from dotloc.evaluation import (
    Frame,
    evaluate_lap,
    load_frames,
    parse_frame_name,
    prediction_path,
    read_label_file,
    read_label_tree,
    read_prediction_file,
    read_toolkit_anno,
    write_prediction_dir,
    write_prediction_file,
)

SETTINGS = settings(
    max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def test_write_and_read_back_exactly(tmp_path: Path) -> None:
    pred = np.array([[1.5, 2.25, 0.123456789012345], [3840.0, 0.0, 1e-9]])
    path = write_prediction_file(tmp_path / "a" / "x_loc.txt", pred)
    assert path.read_text().splitlines()[0] == "1.5 2.25 0.123456789012345"
    np.testing.assert_array_equal(read_prediction_file(path), pred)
    empty = write_prediction_file(tmp_path / "e_loc.txt", np.zeros((0, 3)))
    assert empty.read_text() == ""
    assert read_prediction_file(empty).shape == (0, 3)


def test_blank_lines_comments_and_crlf_are_accepted(tmp_path: Path) -> None:
    path = tmp_path / "p_loc.txt"
    path.write_bytes(b"# x y conf\r\n1 2 0.5\r\n\r\n  3\t4   0.25  # trailing\n")
    np.testing.assert_array_equal(read_prediction_file(path), [[1, 2, 0.5], [3, 4, 0.25]])


@pytest.mark.parametrize(
    ("content", "line", "message"),
    [
        ("1 2 0.5\n1 2\n", 2, "expected 3 columns, got 2"),
        ("1 2 0.5 7\n", 1, "expected 3 columns, got 4"),
        ("1 2 0.5\n\n3 nan 0.1\n", 3, "NaN or inf"),
        ("1 2 inf\n", 1, "NaN or inf"),
        ("1 2 high\n", 1, "non-numeric"),
        ("1,2\n", 1, "expected 3 columns, got 2"),
    ],
)
def test_malformed_rows_name_file_and_line(
    tmp_path: Path, content: str, line: int, message: str
) -> None:
    path = tmp_path / "bad_loc.txt"
    path.write_text(content)
    with pytest.raises(DataError, match=f"bad_loc.txt:{line}: {message}"):
        read_prediction_file(path)


def test_undecodable_bytes_and_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "bin_loc.txt"
    path.write_bytes(b"1 2 0.5\n\xff\xfe\x00\n")
    with pytest.raises(DataError, match="bin_loc.txt:2: not UTF-8"):
        read_prediction_file(path)
    with pytest.raises(DataError, match="not found"):
        read_prediction_file(tmp_path / "nothing_loc.txt")


def test_label_file_has_two_columns(tmp_path: Path) -> None:
    path = tmp_path / "l.txt"
    path.write_text("10 20\n30.5 40\n")
    np.testing.assert_array_equal(read_label_file(path), [[10, 20], [30.5, 40]])
    path.write_text("10 20 0.9\n")
    with pytest.raises(DataError, match="l.txt:1: expected 2 columns"):
        read_label_file(path)


finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@SETTINGS
@given(st.lists(st.tuples(finite, finite, finite), max_size=20))
def test_round_trip_of_any_finite_rows(
    tmp_path: Path, rows: list[tuple[float, float, float]]
) -> None:
    pred = np.array(rows, dtype=np.float64).reshape(-1, 3)
    path = write_prediction_file(tmp_path / "r_loc.txt", pred)
    np.testing.assert_array_equal(read_prediction_file(path), pred)


@SETTINGS
@given(
    st.one_of(
        st.binary(max_size=200),
        st.text(string.printable, max_size=200),
        st.lists(
            st.sampled_from(["1", "-2.5", "nan", "inf", "x", "1e400", " ", "\t", "\n", "#"]),
            max_size=40,
        ).map("".join),
    )
)
def test_garbage_gives_rows_or_data_error(tmp_path: Path, content: bytes | str) -> None:
    path = tmp_path / "g_loc.txt"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    try:
        pred = read_prediction_file(path)
    except DataError as err:
        assert "g_loc.txt" in str(err)
        return
    assert pred.ndim == 2 and pred.shape[1] == 3 and np.isfinite(pred).all()
    # whatever was read goes through the evaluator: a valid AP or the project's DataError
    try:
        frame = Frame(0, 0, [[10.0, 10.0]], pred)
    except DataError:
        return
    for mode in ("toolkit", "strict"):
        assert 0.0 <= evaluate_lap([frame], mode=mode).lmap <= 100.0


def test_parse_frame_name() -> None:
    assert parse_frame_name("0007__0012__61.5") == ("0007", 12)
    assert parse_frame_name("img011042") == ("011", 42)
    with pytest.raises(DataError, match="parse_name"):
        parse_frame_name("frame_12")


def _tree(tmp_path: Path) -> tuple[dict[str, np.ndarray], Path]:
    gt = {
        "0001__0000__60.0": np.array([[100.0, 100.0], [200.0, 200.0]]),
        "0001__0001__60.0": np.array([[50.0, 50.0]]),
        "0002__0000__30.5": np.zeros((0, 2)),
    }
    pred_dir = tmp_path / "preds"
    write_prediction_dir(
        pred_dir,
        {
            "0001__0000__60.0": np.array([[100.0, 101.0, 0.9], [200.0, 200.0, 0.8]]),
            "0002__0000__30.5": np.zeros((0, 3)),
            "0009__0000__10.0": np.array([[1.0, 1.0, 0.1]]),
        },
    )
    return gt, pred_dir


def test_load_frames_and_evaluate(tmp_path: Path) -> None:
    gt, pred_dir = _tree(tmp_path)
    assert prediction_path(pred_dir, "a") == pred_dir / "a_loc.txt"
    with pytest.raises(
        DataError, match="1 labelled image.*0001__0001__60.0_loc.txt.*missing='empty'"
    ):
        load_frames(gt, pred_dir)
    with pytest.warns(UserWarning, match="1 labelled image.*counted as empty"):
        frames, report = load_frames(gt, pred_dir, missing="empty")
    assert report.n_missing == 1 and report.missing == ["0001__0001__60.0"]
    assert report.unexpected == ["0009__0000__10.0"] and report.n_frames == 3
    assert [(f.sequence, f.frame) for f in frames] == [("0001", 0), ("0001", 1), ("0002", 0)]
    # 3 GT points on evaluated frames; two TP (1 px and 0 px away) -> recall 2/3, precision 1
    assert evaluate_lap(frames, thresholds=(5,)).ap[5] == pytest.approx(100 * 2 / 3)
    with pytest.warns(UserWarning, match="skipped with their GT"):
        skipped, _ = load_frames(gt, pred_dir, missing="skip")
    assert len(skipped) == 2
    assert evaluate_lap(skipped, thresholds=(5,)).ap[5] == pytest.approx(100.0)
    with pytest.raises(ConfigError, match="missing="):
        load_frames(gt, pred_dir, missing="ignore")
    with pytest.raises(DataError, match="prediction directory not found"):
        load_frames(gt, tmp_path / "nowhere")


def test_load_frames_passes_image_sizes(tmp_path: Path) -> None:
    gt, pred_dir = _tree(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        frames, _ = load_frames(gt, pred_dir, missing="empty", image_sizes=(3840, 2160))
    assert all(f.image_size == (3840, 2160) for f in frames)
    assert evaluate_lap(frames, relative=True).relative


def test_read_label_tree(tmp_path: Path) -> None:
    (tmp_path / "labels" / "0001").mkdir(parents=True)
    (tmp_path / "labels" / "0001" / "0001__0000__60.0.txt").write_text("1 2\n3 4\n")
    (tmp_path / "labels" / "0001" / "0001__0001__60.0.txt").write_text("")
    tree = read_label_tree(tmp_path / "labels")
    assert sorted(tree) == ["0001__0000__60.0", "0001__0001__60.0"]
    assert tree["0001__0001__60.0"].shape == (0, 2)
    with pytest.raises(DataError, match="0002"):
        read_label_tree(tmp_path / "labels", sequences=["0002"])


def test_read_toolkit_anno(tmp_path: Path) -> None:
    anno = np.array(
        [[0, 0, 90, 40, 110, 60], [2, 1, 0, 0, 20, 20], [0, 2, 10, 10, 30, 30]], dtype=np.int64
    )
    scipy.io.savemat(tmp_path / "0001.mat", {"anno": anno})
    gt = read_toolkit_anno(tmp_path / "0001.mat")
    assert sorted(gt) == [0, 2]
    np.testing.assert_array_equal(gt[0], [[100, 50], [20, 20]])
    assert sorted(read_toolkit_anno(tmp_path / "0001.mat", frame_offset=1)) == [1, 3]
    scipy.io.savemat(tmp_path / "bad.mat", {"boxes": anno})
    with pytest.raises(DataError, match="no 'anno'"):
        read_toolkit_anno(tmp_path / "bad.mat")
    (tmp_path / "junk.mat").write_bytes(b"not a mat file")
    with pytest.raises(DataError, match="junk.mat"):
        read_toolkit_anno(tmp_path / "junk.mat")
