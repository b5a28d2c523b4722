"""Tiny training runs: the shared tiny synthetic set (tests/conftest.py), CPU, a step or two each.

Re-exports what the training tests (and tests/notebooks) import from here.
"""

from __future__ import annotations

from tests.conftest import CONF, ROOT, TINY_SYNTHETIC, compose_train, run_script, tiny_overrides

__all__ = ["CONF", "ROOT", "TINY_SYNTHETIC", "compose_train", "run_script", "tiny_overrides"]
