"""The inference benchmark script runs end to end on a small frame and checks its options."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from tests.conftest import load_benchmark


@pytest.fixture(scope="module")
def bench():
    return load_benchmark("bench_inference")


def test_benchmark_times_every_row_on_a_small_frame(bench, capsys, tmp_path: Path) -> None:
    rows = bench.main(
        ["--width", "256", "--height", "128", "--tiles", "2", "2", "--runs", "1", "--warmup", "0",
         "--json", str(tmp_path / "bench.json")]
    )  # fmt: skip
    assert [r["row"] for r in rows] == ["Dot + PD", "Dot (interpolate)", "Dot + SW 2x2"]
    assert [r["inputs"] for r in rows] == [1, 1, 4]
    assert rows[2]["input_size"] == "128x64"
    assert all(r["eager_ms"] > 0 and r["points"] == 0 for r in rows)
    out = capsys.readouterr().out
    assert "| Dot + SW 2x2 | none (1) | 4 x 128x64 |" in out
    assert "sliding window / PD:" in out
    assert '"rows"' in (tmp_path / "bench.json").read_text()


def test_gpu_options_parse_and_are_refused_without_cuda(bench) -> None:
    if torch.cuda.is_available():
        args = bench.parse_args(["--device", "cuda", "--half", "--encoder", "mit_b2"])
        assert args.half and args.device == "cuda"
        return
    with pytest.raises(SystemExit):
        bench.parse_args(["--device", "cuda", "--half"])
    with pytest.raises(SystemExit):
        bench.parse_args(["--half"])
