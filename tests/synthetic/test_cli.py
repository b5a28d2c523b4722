"""`python src/make_synthetic.py` (dotloc.entry_points.make_synthetic): generation, preview, errors."""

from __future__ import annotations

import cv2

from dotloc.data.synthetic import SyntheticConfig, is_current
from dotloc.entry_points import make_synthetic

ARGS = [
    "--n-train-sequences",
    "1",
    "--n-val-sequences",
    "1",
    "--n-test-sequences",
    "1",
    "--frames-per-sequence",
    "1",
    "--eval-frames-per-sequence",
    "1",
    "--seed",
    "4",
]


def test_cli_generates_a_current_set(tmp_path, capsys):
    assert make_synthetic.main(["--root", str(tmp_path / "set"), "--workers", "1", "--quiet", *ARGS]) == 0
    config = SyntheticConfig(
        n_train_sequences=1,
        n_val_sequences=1,
        n_test_sequences=1,
        frames_per_sequence=1,
        eval_frames_per_sequence=1,
        seed=4,
    )
    assert is_current(tmp_path / "set", config)
    assert "4 frames" in capsys.readouterr().out  # train, val, test and test_held_out


def test_cli_reports_a_bad_option_and_fails(tmp_path, capsys):
    assert make_synthetic.main(["--root", str(tmp_path / "set"), "--preset", "huge"]) == 2
    assert "'preset'" in capsys.readouterr().err


def test_cli_writes_a_preview_sheet(tmp_path):
    out = tmp_path / "docs" / "samples.png"
    assert make_synthetic.main(["--preview", str(out), *ARGS]) == 0
    sheet = cv2.imread(str(out))
    assert sheet.shape[1] == 3 * 512 and sheet.shape[0] > 288
