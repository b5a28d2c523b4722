"""The reference synthetic-data model in the repository: small, float16, and it finds people."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch

from dotloc.checkpoint import read_checkpoint
from dotloc.data.synthetic import SyntheticConfig, render_sequence
from dotloc.evaluation.calibration import true_positives
from dotloc.inference.predict_task import detector_from_config
from tests.conftest import run_script

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "results" / "synthetic_reference" / "synthetic_reference.fp16.ckpt"
#: a set the model never trained on: another generator seed (training frames are stream
#: sequences numbered from a million, validation and test those of seed 0)
UNSEEN = SyntheticConfig(seed=11, n_train_sequences=2, n_val_sequences=1, n_test_sequences=1)


@pytest.fixture(scope="module")
def frames() -> list:
    """Three frames of three sequences of the unseen set, with their head points."""
    return [next(iter(render_sequence(UNSEEN, index, n_frames=1))) for index in (1, 2, 3)]


def test_the_file_is_float16_weights_under_30_mb() -> None:
    assert REFERENCE.stat().st_size < 30 * 2**20
    ckpt = read_checkpoint(REFERENCE)
    assert set(ckpt) == {"state_dict", "hyper_parameters"}
    floats = [v for v in ckpt["state_dict"].values() if v.is_floating_point()]
    assert floats and all(v.dtype == torch.float16 for v in floats)
    assert ckpt["hyper_parameters"]["model"]["encoder"] == "resnet18"


def test_its_operating_point_is_the_one_chosen_on_the_validation_flights() -> None:
    record = json.loads((ROOT / "results/synthetic_reference/evals/support_validation_stage3.json").read_text())
    assert record["flight_sets"].keys() == {"data/flights_a", "data/flights_a_hd"}  # seed-1 flights
    extraction = read_checkpoint(REFERENCE)["hyper_parameters"]["extraction"]
    assert extraction["threshold"] == record["chosen_threshold"]
    assert extraction["isolated_threshold"] == record["chosen_isolated_threshold"]
    assert extraction["support_radius"] == record["chosen_support_radius"]
    # the record's choice is its best candidate: no other swept pair scores higher
    best = max(row["value"] for row in record["support"])
    chosen = [r for r in record["support"] if r["isolated_threshold"] == extraction["isolated_threshold"]
              and r["support_radius"] == extraction["support_radius"]]
    assert chosen and chosen[0]["value"] == best and chosen[0]["chosen_threshold"] == extraction["threshold"]


def test_it_finds_the_people_of_frames_it_never_saw(frames) -> None:
    detector, info = detector_from_config({"ckpt": str(REFERENCE), "device": "cpu"})
    tp = found = predicted = 0
    for frame in frames:
        points = detector([frame.image])[0]
        hits = true_positives(points, frame.points, radius=10.0)
        tp, found, predicted = tp + int(hits.sum()), found + len(frame.points), predicted + len(points)
    assert found > 20  # the frames hold people
    assert tp / found >= 0.6 and tp / max(predicted, 1) >= 0.6, (tp, found, predicted, info)


def test_predict_runs_with_it_right_after_install(frames, tmp_path: Path) -> None:
    image = tmp_path / "frames" / "frame.jpg"
    image.parent.mkdir()
    dense = frames[1]  # 74 people
    cv2.imwrite(str(image), np.ascontiguousarray(dense.image[:, :, ::-1]))
    out = tmp_path / "predicted"
    args = [f"ckpt={REFERENCE}", f"input={image.parent}", f"out={out}", "device=cpu",
            "progress=false", "workers=0"]  # fmt: skip
    done = run_script("predict.py", args)
    assert done.returncode == 0, done.stderr[-3000:]
    with (out / "counts.csv").open() as handle:
        (row,) = list(csv.DictReader(handle))
    assert len(dense.points) > 50
    assert abs(int(row["count"]) - len(dense.points)) <= 0.2 * len(dense.points)
