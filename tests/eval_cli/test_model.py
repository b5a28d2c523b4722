"""A model on the images (``ckpt=``): frame pixels back from padding, resizing and tiles;
points in the padding dropped; extraction options; the blob baseline."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from dotloc.data.issues import DataWarning
from dotloc.data.labels import read_mat_points
from dotloc.errors import ConfigError
from dotloc.eval.eval_task import run_eval
from dotloc.eval.evaluate import evaluate_model
from dotloc.eval.options import InferenceOptions
from dotloc.inference.options import extraction_options
from tests.data.trees import write_dronecrowd
from tests.eval_cli.conftest import compose_eval, synthetic_overrides
from tests.eval_cli.helpers import PeakModel, write_dot_tree

# multiples of 4 (PeakModel puts a point at the corner of its 4 x 4 cell), >= 12 px from the
# left / top border (the toolkit's 10 px clamp)
SEQUENCES = {
    "0001": [[(16, 16), (40, 28), (52, 12)], [(20, 36), (32, 32)]],
    "0002": [[(24, 24), (48, 40)], []],
}


def dot_data(tmp_path: Path, **extra) -> dict:
    root = tmp_path / "tree"
    write_dot_tree(root, {"test": SEQUENCES, "val": SEQUENCES})
    cfg = compose_eval(
        [
            "data=upcount",
            f"data.root={root}",
            "data.frame_size=[64,48]",
            "data.num_workers=0",
            *[f"data.{k}={v}" for k, v in extra.items()],
        ],
        tmp_path / "run",
    )
    return OmegaConf.to_container(cfg.data, resolve=True)


@pytest.mark.parametrize(
    ("data", "options"),
    [
        ({"image_size": "[64,64]"}, {"strategy": "full"}),  # padded 48 -> 64 rows
        ({"image_size": "[128,96]", "pad_mode": "resize"}, {"strategy": "full"}),  # 2x stretched
        ({"image_size": "[64,64]"}, {"strategy": "sliding_window", "tiles": [2, 2]}),
        ({"image_size": "[64,64]"}, {"strategy": "sliding_window", "tiles": 4, "overlap": 8}),
    ],
)
def test_points_come_back_in_frame_pixels(tmp_path, data, options):
    inference = InferenceOptions(batch_size=2, **options)
    result = evaluate_model(PeakModel().eval(), dot_data(tmp_path, **data), "test", inference=inference)
    assert result.lmap == pytest.approx(100.0)
    assert result.f1.f1 == 1.0 and result.counts.mae == 0.0
    frames = {f.name: f for f in result.frames}
    assert set(frames) == {
        f"{s}__{i:04d}__50.0" for s, fs in SEQUENCES.items() for i in range(len(fs))
    }
    first = frames["0001__0000__50.0"]
    assert sorted(map(tuple, first.pred[:, :2])) == sorted(map(tuple, first.gt))
    assert first.image_size == (64, 48) and first.sequence == "0001" and first.frame == 0
    assert result.info["n_pred_in_padding"] == 0


def test_points_in_the_padding_are_dropped_and_counted(tmp_path):
    data = dot_data(tmp_path, image_size="[64,64]")
    result = evaluate_model(PeakModel(padding_peak=True).eval(), data, "test", progress=False)
    assert result.lmap == pytest.approx(100.0)  # the cell at (60, 60) lies below the 48-row frame
    assert result.info["n_pred_in_padding"] == 4
    assert all(np.all(f.pred[:, 1] < 48) for f in result.frames)


def test_model_factor_must_divide_the_input(tmp_path):
    with pytest.raises(ConfigError, match="multiple of the model's factor 8"):
        evaluate_model(PeakModel(factor=8).eval(), dot_data(tmp_path, image_size="[68,48]"), "test")


def test_extraction_options_follow_the_checkpoint():
    trained = {
        "extraction": {"threshold": 0.3, "kernel": 5, "offset": "center", "refine": "quadratic"}
    }
    assert extraction_options(trained) == {
        "threshold": 0.3,
        "kernel": 5,
        "offset": "center",
        "refine": "quadratic",
        "isolated_threshold": None,
        "support_radius": 20.0,
    }
    assert extraction_options(trained, threshold=0.5, refine="none")["threshold"] == 0.5
    assert extraction_options(trained, refine="none")["refine"] is None
    assert extraction_options({"official": {"obj_threshold": 0.25}})["threshold"] == 0.25
    assert extraction_options(None) == {
        "threshold": 0.2,
        "kernel": 3,
        "offset": 0.0,
        "refine": None,
        "isolated_threshold": None,
        "support_radius": 20.0,
    }
    supported = {"extraction": {"threshold": 0.2, "isolated_threshold": 0.45, "support_radius": 16}}
    got = extraction_options(supported)
    assert (got["isolated_threshold"], got["support_radius"]) == (0.45, 16.0)
    assert extraction_options(supported, isolated_threshold="none")["isolated_threshold"] is None
    # a threshold raised above the saved isolated threshold is refused, naming both
    with pytest.raises(ConfigError, match=r"isolated_threshold=0.45: .* the threshold \(0.5\)"):
        extraction_options(supported, threshold=0.5)


def test_sliding_window_on_a_checkpoint(tiny_data, tiny_ckpt, tmp_path):
    out = tmp_path / "run"
    cfg = compose_eval(
        [
            f"ckpt={tiny_ckpt}",
            "strategy=sliding_window",
            "tiles=[2,2]",
            "overlap=16",
            *synthetic_overrides(tiny_data),
        ],
        out,
    )
    result = run_eval(cfg)
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["run"]["strategy"] == "sliding_window" and doc["run"]["tiles"] == [2, 2]
    assert doc["run"]["model"] == {
        "encoder": "resnet18",
        "stem": "pd",
        "factor": 4,
        "readout": "sigmoid",
    }
    assert doc["n_pred"] == sum(len(f.pred) for f in result.frames) > 0  # random weights, 0.05
    assert len(list((out / "predictions").glob("*_loc.txt"))) == doc["n_images"] == 2


def test_blob_baseline_is_tuned_on_val_and_finds_dark_heads(tmp_path):
    root = tmp_path / "tree"
    write_dot_tree(root, {"test": SEQUENCES, "val": SEQUENCES}, dark=True)
    out = tmp_path / "run"
    cfg = compose_eval(
        [
            "baseline=blob",
            "data=upcount",
            f"data.root={root}",
            "data.frame_size=[64,48]",
            "data.image_size=[64,64]",
            "data.num_workers=0",
            "blob.sigmas=[1.0,2.0]",
            "blob.thresholds=[0.02,0.1]",
        ],
        out,
    )
    result = run_eval(cfg)
    assert result.lmap == pytest.approx(100.0)
    with (out / "blob_tuning.csv").open() as handle:
        table = list(csv.DictReader(handle))
    assert len(table) == 4 and sum(r["selected"] == "True" for r in table) == 1
    chosen = next(r for r in table if r["selected"] == "True")
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["run"]["method"] == "blob" and doc["run"]["tuned_on"] == "val"
    assert doc["run"]["detector"]["sigma"] == float(chosen["sigma"])
    assert doc["run"]["detector"]["threshold"] == float(chosen["threshold"])
    assert len(list((out / "predictions").glob("*_loc.txt"))) == 4
    assert (out / "lap_curve.png").is_file() and (out / "per_sequence.csv").is_file()


def test_dronecrowd_images_are_scored_against_their_mat_files(tmp_path):
    root = write_dronecrowd(tmp_path / "dc", {"test": {1: 2, 7: 1}}, size=(64, 48))
    cfg = compose_eval(
        [
            "data=dronecrowd",
            f"data.root={root}",
            "data.frame_size=[64,48]",
            "data.image_size=[64,64]",
            "data.num_workers=0",
        ],
        tmp_path / "run",
    )
    data = OmegaConf.to_container(cfg.data, resolve=True)
    result = evaluate_model(PeakModel().eval(), data, "test", progress=False)
    keys = {(f.sequence, f.frame): f for f in result.frames}
    assert set(keys) == {("001", 1), ("001", 2), ("007", 1)}
    for (clip, frame), f in keys.items():
        mat = root / "test_data" / "ground_truth" / f"GT_img{clip}{frame:03d}.mat"
        np.testing.assert_array_equal(f.gt, read_mat_points(mat))
    assert result.info["dataset"] == "dronecrowd" and result.lap.n_gt_total == 6


def test_image_gt_is_the_label_files_as_written(tmp_path):
    """The loader's orig_points are the GT: unclipped, like the label files and the toolkit."""
    root = tmp_path / "tree"
    frames = {"0001": [[(16, 16), (40, 28), (64.5, 20)]]}  # 64.5 lies beyond the 64-px frame
    gt = write_dot_tree(root, {"test": frames})
    cfg = compose_eval(
        ["data=upcount", f"data.root={root}", "data.frame_size=[64,48]",
         "data.image_size=[64,64]", "data.num_workers=0"],
        tmp_path / "run",
    )
    data = OmegaConf.to_container(cfg.data, resolve=True)
    with pytest.warns(DataWarning, match="1 point.* outside the frame .* clipped"):  # training's
        result = evaluate_model(PeakModel().eval(), data, "test", progress=False)
    (frame,) = result.frames
    np.testing.assert_array_equal(frame.gt, gt["0001__0000__50.0"])
    assert frame.gt.dtype == np.float64 and frame.gt[2, 0] == 64.5
    assert result.info["n_gt_outside_frame"] == 1
    assert result.lap.n_gt_total == 3 and result.f1.tp == 2 and result.f1.fn == 1
