"""benchmarks/bench_tracking.py: its option parsing and the ablation on a tiny flight."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dotloc.data.synthetic.flights import flight_config, write_flights
from tests.conftest import load_benchmark


@pytest.fixture(scope="module")
def bench():
    return load_benchmark("bench_tracking")


def test_tracker_changes_parse_numbers_and_refuse_the_rest(bench) -> None:
    assert bench.tracker_changes(["max_distance=12", "max_missed=5", "edge_confidence=0.6"]) == {
        "max_distance": 12.0,
        "max_missed": 5,
        "edge_confidence": 0.6,
    }
    assert isinstance(bench.tracker_changes(["max_missed=5"])["max_missed"], int)
    with pytest.raises(SystemExit, match="'motion=static'.*KEY one of"):
        bench.tracker_changes(["motion=static"])  # not a numeric option
    with pytest.raises(SystemExit, match="'appearance=1'.*KEY one of"):
        bench.tracker_changes(["appearance=1"])
    with pytest.raises(SystemExit, match="'twelve' is not a number"):
        bench.tracker_changes(["max_distance=twelve"])
    with pytest.raises(SystemExit, match="give KEY=VALUE"):
        bench.tracker_changes(["max_distance"])


def test_ablation_applies_tracker_changes_to_every_dotloc_row(
    bench, tmp_path: Path, capsys
) -> None:
    write_flights(
        tmp_path / "flights", flight_config(n_flights=1, seed=3, image_size=(160, 96)), n_frames=4
    )
    labels = [
        "max-pairs tracker (+ CMC)",
        "+ unique-people merging (stitching; dotloc_plus before)",
    ]
    out = tmp_path / "ablation.json"
    bench.main(
        ["ablation", "--flights", str(tmp_path / "flights"), "--only", *labels,
         "--tracker", "max_distance=12", "--json", str(out)]
    )  # fmt: skip
    rows = json.loads(out.read_text())
    assert [r["variant"] for r in rows] == labels
    assert all(r["tracker"]["max_distance"] == 12.0 for r in rows)
    assert rows[0]["tracker"]["assignment"] == "max_pairs"  # the rest of each row is its own
    assert rows[1]["stitch"] is not None and rows[0]["stitch"] is None
    assert all(0.0 <= r["hota"] <= 1.0 for r in rows)
    table = capsys.readouterr().out
    assert table.count("\n| ") >= 2 and labels[1] in table
    # each row's factors against the reference row (the first here): 1 for the reference
    assert "Factors against 'max-pairs tracker (+ CMC)'" in table
    ref = rows[0]["vs_reference"]["tr_nmae"]
    assert ref["estimate"] == 1.0 and ref["ci"] == [1.0, 1.0]
    flights = rows[1]["per_flight"]
    assert len(flights) == 1 and flights[0]["gt_ids"] > 0
    with pytest.raises(SystemExit, match="--reference 'best' is not a row"):
        bench.main(["ablation", "--flights", str(tmp_path / "flights"), "--reference", "best"])
    bench.main(["ablation", "--flights", str(tmp_path / "flights"), "--only", labels[1]])
    assert "the reference row 'max-pairs tracker (+ CMC)' was not run" in capsys.readouterr().out


def test_camera_residuals_on_a_tiny_flight(bench, tmp_path: Path, capsys) -> None:
    write_flights(
        tmp_path / "flights", flight_config(n_flights=1, seed=5, image_size=(256, 144)), n_frames=4
    )
    out = tmp_path / "camera.json"
    bench.main(["camera", "--flights", str(tmp_path / "flights"), "--json", str(out)])
    rows = json.loads(out.read_text())
    table = capsys.readouterr().out
    assert "| flight | rotation per frame" in table
    assert len(rows) == 1
    for row in rows:  # each method's residuals, in pixels, ordered
        for method in ("phase_correlation", "ecc", "optical_flow"):
            r = row[method]
            assert 0.0 <= r["median_px"] <= r["p90_px"] <= r["p99_px"]
