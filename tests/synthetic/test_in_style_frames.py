"""In-style frames (train, val, test) are frozen: trained checkpoints and reported scores use them.

The constants were computed from the generator before the held-out split was matched to its
twins (generator version 3, commit a72df7e): SHA-256 (first 32 hex digits) of every frame's stem
and raw RGB pixels, and of its stem and label text, per sequence. A change to rendering that
moves an in-style pixel or label fails here; regenerate the constants only on purpose (and bump
``GENERATOR_VERSION``). A different OpenCV build could move pixels too: then the labels' hashes
still tell whether the geometry changed.
"""

from __future__ import annotations

import hashlib

from dotloc.data.synthetic import SequenceRenderer, SyntheticConfig, format_points, plan_sequences

CONFIG = SyntheticConfig(
    n_train_sequences=2,
    n_val_sequences=1,
    n_test_sequences=2,
    frames_per_sequence=2,
    eval_frames_per_sequence=2,
    seed=3,
)

#: sequence -> (split, pixels hash, labels hash)
FROZEN = {
    "0001": ("test", "a46f4fafd743d3770d494324a9ef9a80", "b4f2c824c4a92a4873dbe100235ab8ea"),
    "0002": ("train", "0ffb0f13ae3a246f4818dd5eb5a3bbba", "4fad07aaaeb1406739a205c1741c2cfa"),
    "0003": ("test", "cfb5ffd7a97c2608d24cdc29e322e8a3", "b72bc0f8b48fb3ae0f7541e992a1fca9"),
    "0004": ("train", "a655e40333f77ea45d8049cec0b67ebb", "8c0f9bae2dbb9d369020e42a9b78eda4"),
    "0005": ("val", "8a0a9e533cb900264f1c42d48b3ddb41", "6071a919ce2eb0b2d76c9c5d32ab003b"),
}


def test_in_style_frames_and_labels_are_unchanged():
    found = {}
    for plan in plan_sequences(CONFIG):
        if plan.held_out:
            continue
        pixels, labels = hashlib.sha256(), hashlib.sha256()
        for frame in SequenceRenderer(CONFIG, plan):
            pixels.update(frame.stem.encode())
            pixels.update(frame.image.tobytes())
            labels.update(frame.stem.encode())
            labels.update(format_points(frame.points).encode())
        found[plan.name] = (plan.split, pixels.hexdigest()[:32], labels.hexdigest()[:32])
    assert {k: (v[0], v[2]) for k, v in found.items()} == {
        k: (v[0], v[2]) for k, v in FROZEN.items()
    }, "in-style labels changed"
    assert found == FROZEN, "in-style pixels changed"
