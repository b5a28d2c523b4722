"""Label, split and prediction files treat a UTF-8 BOM and commas alike."""

from __future__ import annotations

import numpy as np

from dotloc.data.labels import read_points
from dotloc.evaluation.prediction_files import read_prediction_file


def test_a_label_file_with_a_bom_reads_like_one_without(tmp_path) -> None:
    plain, bom = tmp_path / "a.txt", tmp_path / "b.txt"
    plain.write_text("12 5\n3.5,7\n")
    bom.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    np.testing.assert_array_equal(read_points(bom), [[12, 5], [3.5, 7]])
    np.testing.assert_array_equal(read_points(bom), read_points(plain))


def test_a_prediction_file_takes_commas_and_a_bom(tmp_path) -> None:
    path = tmp_path / "a_loc.txt"
    path.write_bytes(b"\xef\xbb\xbf1,2,0.5\n3, 4, 0.25  # note\n5 6 0.125\n")
    np.testing.assert_array_equal(
        read_prediction_file(path), [[1, 2, 0.5], [3, 4, 0.25], [5, 6, 0.125]]
    )
