"""A synthetic set is never replaced behind the user's back: a set of other options is
refused naming the difference (``+data.synthetic.regenerate=true`` replaces it), and not even
then while another process reads it."""

from __future__ import annotations

import subprocess
import sys

import pytest

from dotloc.data.synthetic import ensure_synthetic, is_current, read_manifest
from dotloc.data.synthetic.config import SyntheticConfig
from dotloc.errors import DataError

from ..conftest import ONE_FRAME_SYNTHETIC
from .conftest import ROOT

ONE = {**ONE_FRAME_SYNTHETIC, "seed": 4}

READER = """
import sys, time
from dotloc.data.synthetic import ensure_synthetic
ensure_synthetic(sys.argv[1], {opts!r}, workers=1, progress=False)
print("reading", flush=True)
time.sleep(120)
"""


def test_a_set_read_by_another_process_is_not_replaced_even_on_request(tmp_path) -> None:
    root = ensure_synthetic(tmp_path / "set", dict(ONE), workers=1, progress=False)
    reader = subprocess.Popen(
        [sys.executable, "-c", READER.format(opts=ONE), str(root)],
        cwd=ROOT, stdout=subprocess.PIPE, text=True,
    )
    try:
        assert reader.stdout.readline().strip() == "reading"
        other = {**ONE, "seed": 5}
        with pytest.raises(DataError, match=r"other options \(seed: 4 here, 5 requested\)"):
            ensure_synthetic(root, other, workers=1, progress=False)
        with pytest.raises(DataError, match=r"another process is reading this synthetic set"):
            ensure_synthetic(root, {**other, "regenerate": True}, workers=1, progress=False)
        assert is_current(root, SyntheticConfig(**ONE))
    finally:
        reader.kill()
        reader.wait()
    # once no one reads it, regenerate=true replaces it
    ensure_synthetic(root, {**ONE, "seed": 5, "regenerate": True}, workers=1, progress=False)
    assert read_manifest(root)["params"]["seed"] == 5
