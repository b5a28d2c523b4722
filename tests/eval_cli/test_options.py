"""The option groups built once from conf/eval.yaml, the data module built by ``instantiate``."""

from __future__ import annotations

from pathlib import Path

import pytest
from omegaconf import OmegaConf

from dotloc.data.datamodule import DotDataModule
from dotloc.errors import ConfigError
from dotloc.eval.loading import build_datamodule, split_loader
from dotloc.eval.options import BlobTuning, InferenceOptions, ScoringOptions
from tests.eval_cli.conftest import compose_eval
from tests.eval_cli.helpers import write_dot_tree


def test_inference_options_from_the_eval_config(tmp_path):
    cfg = compose_eval(
        ["strategy=sliding_window", "tiles=[3,2]", "overlap=8", "input_size=[96,64]",
         "batch_size=2", "threshold=0.3", "refine=none"],
        tmp_path,
    )
    options = InferenceOptions.from_config(cfg)
    assert options == InferenceOptions(
        "sliding_window", [3, 2], 8, (96, 64), 2, None, 0.3, None, None, "none"
    )
    assert options.predict_kwargs() == {
        "strategy": "sliding_window",
        "tiles": [3, 2],
        "overlap": 8,
        "input_size": (96, 64),
        "batch_size": 2,
        "half": None,
        "threshold": 0.3,
        "kernel": 3,
        "offset": 0.0,
        "refine": None,
        "isolated_threshold": None,
        "support_radius": 20.0,
    }
    assert options.run_info()["tiles"] == [3, 2] and options.run_info()["input_size"] == [96, 64]
    assert InferenceOptions(tiles=[3, 2]).run_info()["tiles"] is None  # full frames: no tiles


def test_extraction_left_unset_comes_from_the_checkpoint():
    saved = {"extraction": {"threshold": 0.4, "kernel": 5, "offset": "center", "refine": None}}
    resolved = InferenceOptions(kernel=7).resolved(saved, source="a.ckpt")
    assert (resolved.threshold, resolved.kernel, resolved.offset) == (0.4, 7, "center")
    with pytest.raises(ConfigError, match="a.ckpt saves extraction threshold 2"):
        InferenceOptions().resolved({"extraction": {"threshold": 2}}, source="a.ckpt")


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"tiles": "many"}, r"tiles='many': give \[columns, rows\]"),
        ({"input_size": [64]}, r"input_size=\[64\]: give \[width, height\]"),
    ],
)
def test_bad_inference_options_name_the_option(options, message):
    with pytest.raises(ConfigError, match=message):
        InferenceOptions(**options)


def test_scoring_options_from_the_eval_config(tmp_path):
    cfg = compose_eval(["mode=strict", "thresholds=[5,10]", "relative=true"], tmp_path)
    assert ScoringOptions.from_config(cfg) == ScoringOptions("strict", [5, 10], True)
    assert ScoringOptions.from_config(compose_eval([], tmp_path)) == ScoringOptions()


def test_blob_tuning_from_the_blob_node(tmp_path):
    node = OmegaConf.to_container(compose_eval(["blob.sigmas=[1.0,2.0]"], tmp_path).blob)
    grid = BlobTuning.from_mapping(node)
    assert grid.tuner_kwargs() == {
        "sigmas": [1.0, 2.0],
        "thresholds": [0.005, 0.01, 0.02, 0.04, 0.08],
        "polarities": ["dark"],
        "channel": "green",
        "select_by": "lmap",
    }
    assert BlobTuning.from_mapping(None) == BlobTuning()


@pytest.mark.parametrize(
    ("blob", "message"),
    [
        ({"sigma": 2.0}, r"blob: unknown option\(s\) \['sigma'\]; known: \['channel'"),
        ({"thresholds": [0.02, 1.5]}, r"blob.thresholds holds 1.5: .* below 1"),
        ({"max_val_images": 0}, r"blob.max_val_images=0: use a positive number"),
    ],
)
def test_bad_blob_options_name_the_option(blob, message):
    with pytest.raises(ConfigError, match=message):
        BlobTuning.from_mapping(blob)


def _tree_data(tmp_path: Path) -> dict:
    root = tmp_path / "tree"
    write_dot_tree(root, {"val": {"0001": [[(16, 16)], [(20, 20)], [(24, 24)], [(28, 28)]]}})
    cfg = compose_eval(
        ["data=upcount", f"data.root={root}", "data.frame_size=[64,48]",
         "data.image_size=[64,64]", "data.mask_size=[16,16]", "data.num_workers=0"],
        tmp_path / "run",
    )
    return OmegaConf.to_container(cfg.data, resolve=True)


def test_the_data_module_is_instantiated_from_the_node(tmp_path):
    data = _tree_data(tmp_path)
    assert data["_target_"] == "dotloc.data.DotDataModule"
    module = build_datamodule(data, eval_batch_size=3)
    assert isinstance(module, DotDataModule) and module.eval_batch_size == 3
    plain = build_datamodule({k: v for k, v in data.items() if not k.startswith("_")})
    assert isinstance(plain, DotDataModule)  # no _target_: the DotDataModule
    loader = split_loader(module, "val", limit=2)  # two frames spread over the four
    assert [s["stem"] for s in loader.dataset] == ["0001__0000__50.0", "0001__0003__50.0"]


def test_data_module_errors_are_config_errors(tmp_path):
    data = _tree_data(tmp_path)
    with pytest.raises(ConfigError, match=r"data: .*'colour'.*see conf/data/\*.yaml"):
        build_datamodule({**data, "colour": "red"})
    with pytest.raises(ConfigError, match=r"data.pad_mode: got 'stretch'"):  # not wrapped
        build_datamodule({**data, "pad_mode": "stretch"})
