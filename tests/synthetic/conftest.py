"""Shared tiny synthetic sets for the synthetic-data tests (generated once per test session)."""

from __future__ import annotations

import pytest

from dotloc.data.synthetic import SyntheticConfig, generate_synthetic

TINY = {
    "n_train_sequences": 3,
    "n_val_sequences": 1,
    "n_test_sequences": 1,
    "frames_per_sequence": 2,
    "eval_frames_per_sequence": 2,
    "seed": 3,
}


@pytest.fixture(scope="session")
def tiny_config() -> SyntheticConfig:
    """Five short sequences at the small preset."""
    return SyntheticConfig(**TINY)


@pytest.fixture(scope="session")
def tiny_root(tmp_path_factory, tiny_config):
    """The tiny set generated once, single process."""
    return generate_synthetic(
        tmp_path_factory.mktemp("synthetic") / "set", tiny_config, workers=1, progress=False
    )
