"""The held-out split shows as many people as the in-style test split.

Each held-out sequence matches the labelled heads of its in-style twin (same altitude, same
crowd size), so the two test scores differ by style, not by how crowded the frames are.
"""

from __future__ import annotations

import numpy as np
import pytest

from dotloc.data.synthetic import SyntheticConfig, generate_synthetic, read_manifest
from dotloc.data.synthetic.crowd import Crowd, sample_looks
from dotloc.data.synthetic.mirror import labelled_heads, match_crowd

CONFIG = SyntheticConfig(
    n_train_sequences=1,
    n_val_sequences=1,
    n_test_sequences=4,
    frames_per_sequence=1,
    eval_frames_per_sequence=3,
    seed=1,
)


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    return generate_synthetic(
        tmp_path_factory.mktemp("held_out_density") / "set", CONFIG, workers=1, progress=False
    )


def _heads(root, sequence: str) -> list[int]:
    files = sorted((root / "labels" / sequence).glob("*.txt"))
    return [len(f.read_text(encoding="ascii").splitlines()) for f in files]


def test_held_out_frames_hold_as_many_heads_as_the_in_style_test(root):
    splits = {s: (root / f"{s}.txt").read_text().split() for s in ("test", "test_held_out")}
    per_frame = {
        s: [c for name in names for c in _heads(root, name)] for s, names in splits.items()
    }
    assert len(per_frame["test"]) == len(per_frame["test_held_out"]) == 4 * 3
    test, held = np.mean(per_frame["test"]), np.mean(per_frame["test_held_out"])
    assert test > 10
    assert abs(held - test) <= 0.1 * test, (test, held)
    points = read_manifest(root)["points"]
    assert points["test"] == sum(per_frame["test"])
    assert points["test_held_out"] == sum(per_frame["test_held_out"])


def test_every_held_out_sequence_matches_its_twin(root):
    manifest = read_manifest(root)
    twins = zip(manifest["splits"]["test"], manifest["splits"]["test_held_out"])
    for test, held in twins:
        assert manifest["altitudes"][test] == manifest["altitudes"][held]
        a, b = sum(_heads(root, test)), sum(_heads(root, held))
        assert abs(a - b) <= 3, (test, held, a, b)  # one person seen in every frame at most


def test_labelled_heads_inside_the_view_and_not_occluded():
    occluded = np.zeros((4, 6), np.uint8)
    occluded[2, 3] = 1
    heads = np.array([[0, 0], [5, 3], [-0.1, 1], [3.2, 1.9], [5.2, 1], [2.4, 2.6]])
    assert labelled_heads(heads, occluded, (6, 4)).tolist() == [0, 1, 5]


def _crowd(n: int, frames: int = 2) -> Crowd:
    z = np.zeros((n, 2))
    looks = sample_looks(np.random.default_rng(0), n, 10.0)
    return Crowd(z, z, np.zeros((frames, n, 2)), np.zeros(n), np.zeros(n, bool), **looks)


def _once(crowd: Crowd) -> np.ndarray:
    seen = np.zeros((2, len(crowd)), bool)
    seen[0] = True  # every person is labelled in the first of two frames
    return seen


def test_match_crowd_grows_the_crowd_then_keeps_as_many_people_as_needed():
    asked = []

    def sample(n: int) -> Crowd:
        asked.append(n)
        return _crowd(n)

    crowd = match_crowd(sample, _once, total=7, target=3, cap=100, rng=np.random.default_rng(0))
    assert asked == [3, 8]  # 3 * 1.1 * 7 / 3 -> 8 people
    assert len(crowd) == 7 and crowd.sway.shape == (2, 7, 2)
    asked.clear()
    crowd = match_crowd(sample, _once, total=7, target=3, cap=5, rng=np.random.default_rng(0))
    assert asked == [3, 5] and len(crowd) == 5  # the cap stops the growth: all of them
