"""Caching: the set is regenerated when its parameters change or it is incomplete, not otherwise."""

from __future__ import annotations

import dataclasses
import json
import shutil

import cv2
import numpy as np
import pytest

from dotloc.data.synthetic import (
    MANIFEST,
    SyntheticConfig,
    config_hash,
    ensure_synthetic,
    is_current,
    read_manifest,
    read_stats,
)
from dotloc.data.synthetic import generate as generate_module
from dotloc.data.synthetic.manifest import MARKER
from dotloc.errors import DataError

from ..conftest import ONE_FRAME_SYNTHETIC

ONE = {**ONE_FRAME_SYNTHETIC, "seed": 9}


@pytest.fixture(scope="module")
def one_root(tmp_path_factory):
    """A three-frame set generated once for this module; tests copy it before damaging it."""
    return ensure_synthetic(
        tmp_path_factory.mktemp("one") / "set", SyntheticConfig(**ONE), workers=1, progress=False
    )


def _copy(root, tmp_path):
    return shutil.copytree(root, tmp_path / "set")


def _forbid_generation(monkeypatch):
    def fail(*args, **kwargs):
        raise AssertionError("the set was regenerated")

    monkeypatch.setattr(generate_module, "_generate_locked", fail)


def test_ensure_generates_once_then_reuses(one_root, tmp_path, monkeypatch):
    config = SyntheticConfig(**ONE)
    root = _copy(one_root, tmp_path)
    manifest = read_manifest(root)
    assert manifest["hash"] == config_hash(config)
    assert manifest["params"] == config.params()
    assert not (root / MARKER).exists()
    _forbid_generation(monkeypatch)
    assert ensure_synthetic(root, config, progress=False) == root
    assert ensure_synthetic(root, dict(ONE), progress=False) == root  # a mapping works too


def test_a_set_of_other_options_is_refused_naming_them_or_regenerated_on_request(
    one_root, tmp_path
):
    config = SyntheticConfig(**ONE)
    root = _copy(one_root, tmp_path)
    changed = dataclasses.replace(config, jpeg_quality=70)
    assert not is_current(root, changed)
    with pytest.raises(DataError, match=r"made with other options \(jpeg_quality: 92 here, 70 "
                       r"requested\).*\+data.synthetic.regenerate=true"):
        ensure_synthetic(root, changed, workers=1, progress=False)
    assert is_current(root, config)  # kept unchanged
    ensure_synthetic(root, {**ONE, "jpeg_quality": 70, "regenerate": True}, workers=1, progress=False)
    assert read_manifest(root)["params"]["jpeg_quality"] == 70
    assert is_current(root, changed) and not is_current(root, config)


@pytest.mark.parametrize("damage", ["no_manifest", "marker_left", "file_missing", "bad_json"])
def test_an_interrupted_or_damaged_set_is_redone(one_root, tmp_path, damage):
    config = SyntheticConfig(**ONE)
    root = _copy(one_root, tmp_path)
    assert is_current(root, config)
    if damage == "no_manifest":
        (root / MANIFEST).unlink()
        (root / MARKER).write_text("x")  # what an interrupted run leaves
    elif damage == "marker_left":
        (root / MARKER).write_text("x")
    elif damage == "file_missing":
        next((root / "images").rglob("*.jpg")).unlink()
    else:
        (root / MANIFEST).write_text("{not json")
    assert not is_current(root, config)
    ensure_synthetic(root, config, workers=1, progress=False)
    assert is_current(root, config)
    assert len(list((root / "images").rglob("*.jpg"))) == 4  # one held-out test frame too


def test_a_foreign_folder_is_never_overwritten(tmp_path):
    root = tmp_path / "upcount"
    (root / "images").mkdir(parents=True)
    (root / "train.txt").write_text("0001\n")
    with pytest.raises(DataError, match="refusing to overwrite"):
        ensure_synthetic(root, SyntheticConfig(**ONE), progress=False)
    assert (root / "train.txt").read_text() == "0001\n"


def test_stats_are_the_train_splits_rgb_mean_and_std(tiny_root):
    mean, std = read_stats(tiny_root)
    pixels = []
    for name in (tiny_root / "train.txt").read_text().split():
        for path in sorted((tiny_root / "images" / name).glob("*.jpg")):
            pixels.append(cv2.imread(str(path))[..., ::-1].reshape(-1, 3) / 255.0)
    pixels = np.concatenate(pixels)
    assert mean == pytest.approx(pixels.mean(axis=0), abs=1e-9)
    assert std == pytest.approx(pixels.std(axis=0), abs=1e-7)
    stored = json.loads((tiny_root / MANIFEST).read_text())["stats"]
    assert stored["split"] == "train" and len(stored["mean"]) == 3


def test_read_stats_without_a_manifest_says_what_to_do(tmp_path):
    with pytest.raises(DataError, match="synthetic.json"):
        read_stats(tmp_path)


def test_the_hash_follows_every_parameter():
    base = SyntheticConfig()
    assert config_hash(base) == config_hash(SyntheticConfig())
    for change in (
        {"seed": 1},
        {"preset": "fullhd"},
        {"noise": False},
        {"frames_per_sequence": 9},
        {"altitude_range": (30.0, 90.0)},
    ):
        assert config_hash(dataclasses.replace(base, **change)) != config_hash(base)
