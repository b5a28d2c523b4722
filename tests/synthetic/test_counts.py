"""Per-frame counts: long-tailed from 0 to about a thousand, a mean of a few tens, all in frame."""

from __future__ import annotations

import numpy as np

from dotloc.data.synthetic import SyntheticConfig, generate_synthetic, plan_sequences, read_manifest


def test_planned_counts_are_long_tailed_with_a_mean_of_a_few_tens():
    config = SyntheticConfig(n_train_sequences=3000, n_val_sequences=0, n_test_sequences=0, seed=11)
    plans = plan_sequences(config)
    counts = np.array([p.target_count for p in plans])
    altitudes = np.array([p.altitude for p in plans])
    assert 15 <= counts.mean() <= 60
    assert np.median(counts) < counts.mean()  # long tail
    assert counts.max() >= 400 and counts.max() <= 1000
    assert 0.01 <= (counts == 0).mean() <= 0.1
    assert altitudes.min() >= 26.0 and altitudes.max() <= 101.0
    assert 50 <= altitudes.mean() <= 70
    assert np.allclose(altitudes, np.round(altitudes, 1))


def test_max_count_caps_the_crowds():
    plans = plan_sequences(SyntheticConfig(n_train_sequences=200, max_count=10, seed=2))
    assert max(p.target_count for p in plans) == 10


def test_splits_are_stratified_by_altitude():
    plans = plan_sequences(
        SyntheticConfig(n_train_sequences=70, n_val_sequences=15, n_test_sequences=15, seed=4)
    )
    for split in ("val", "test"):
        alts = sorted(p.altitude for p in plans if p.split == split)
        assert alts[0] < 45 and alts[-1] > 75  # each split spans the altitude range
    assert sum(p.split == "train" for p in plans) == 70


def test_an_empty_sequence_writes_empty_label_files(tmp_path):
    seed = next(
        s
        for s in range(100)
        if plan_sequences(
            SyntheticConfig(
                n_train_sequences=1,
                n_val_sequences=0,
                n_test_sequences=0,
                empty_sequence_fraction=1.0,
                seed=s,
            )
        )[0].target_count
        == 0
    )
    config = SyntheticConfig(
        n_train_sequences=1,
        n_val_sequences=0,
        n_test_sequences=0,
        frames_per_sequence=2,
        empty_sequence_fraction=1.0,
        seed=seed,
    )
    root = generate_synthetic(tmp_path / "empty", config, workers=1, progress=False)
    labels = sorted((root / "labels").rglob("*.txt"))
    assert len(labels) == 2 and all(p.stat().st_size == 0 for p in labels)
    assert read_manifest(root)["count_per_frame"]["empty_frames"] == 2
