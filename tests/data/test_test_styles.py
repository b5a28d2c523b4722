"""data.test_styles: the synthetic set's test split in the training styles or in held-out ones."""

from __future__ import annotations

import pytest

from dotloc.data.datamodule import DotDataModule
from dotloc.data.synthetic import SyntheticConfig, generate_synthetic
from dotloc.errors import ConfigError
from dotloc.evaluation.ground_truth import split_ground_truth

TINY = {
    "n_train_sequences": 2,
    "n_val_sequences": 1,
    "n_test_sequences": 2,
    "frames_per_sequence": 1,
    "eval_frames_per_sequence": 1,
    "seed": 11,
}


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    return generate_synthetic(
        tmp_path_factory.mktemp("styles") / "set", SyntheticConfig(**TINY), workers=1, progress=False
    )


def _module(root, **kwargs) -> DotDataModule:
    return DotDataModule(
        "synthetic", root, (512, 288), (128, 72), num_workers=0, synthetic=TINY, **kwargs
    )


@pytest.mark.parametrize(("styles", "split_file"), [("in_style", "test"), ("held_out", "test_held_out")])
def test_the_test_split_follows_test_styles(root, styles, split_file):
    module = _module(root, test_styles=styles)
    module.setup("test")
    expected = (root / f"{split_file}.txt").read_text().split()
    sequences = {s["sequence_name"] for s in module.datasets["test"]}
    assert sequences == set(expected) and len(expected) == 2
    assert module.split_file("test") == split_file and module.split_file("val") == "val"
    labels = split_ground_truth(module.dataset, module.root, module.split_file("test"), module.fold)
    assert {seq for seq, _ in labels.keys.values()} == set(expected)


def test_in_style_and_held_out_test_sequences_differ(root):
    assert not set((root / "test.txt").read_text().split()) & set(
        (root / "test_held_out.txt").read_text().split()
    )


def test_unknown_test_styles_are_refused(root):
    with pytest.raises(ConfigError, match="test_styles='unseen'"):
        _module(root, test_styles="unseen")


def test_real_datasets_have_no_held_out_styles(tmp_path):
    with pytest.raises(ConfigError, match="synthetic set only"):
        DotDataModule("upcount", tmp_path, (64, 48), (16, 12), test_styles="held_out")
