"""benchmarks/gpu_check.py: its CPU version runs every row and writes the table as JSON."""

from __future__ import annotations

import json
import math

import pytest
import torch

from tests.conftest import load_benchmark


@pytest.fixture(scope="module")
def gpu_check():
    return load_benchmark("gpu_check")


@pytest.mark.slow
def test_latency_and_training_step_rows_on_the_cpu(gpu_check) -> None:
    cpu = torch.device("cpu")
    latency = gpu_check.latency(gpu_check.TINY, cpu, 1, lambda: None)
    assert latency["row"] == "latency_bf16" and latency["encoder"] == "mit_b0"
    assert latency["size"] == "256x160" and latency["ms"] > 0
    step = gpu_check.train_step(gpu_check.TINY, cpu, 2, "bf16-mixed", 1, lambda: None)
    assert step["ms"] > 0 and math.isclose(step["samples_per_s"], 2000 / step["ms"], abs_tol=0.01)
    assert step["peak_gib"] is None  # no GPU memory to report


def test_table_lists_every_row_and_its_error() -> None:
    gpu_check = load_benchmark("gpu_check")
    text = gpu_check.table([
        {"row": "loader", "workers": 1, "samples_per_s": 3.5},
        {"row": "ddp", "ok": False, "error": "Traceback\nRuntimeError: NCCL error"},
    ])
    lines = text.splitlines()
    assert "loader" in lines[0] and "workers=1" in lines[0] and "samples_per_s=3.5" in lines[0]
    assert "ok=False" in lines[1] and lines[2].strip() == "error: RuntimeError: NCCL error"


@pytest.mark.slow
def test_tiny_run_writes_every_row(gpu_check, tmp_path, capsys) -> None:
    out = tmp_path / "gpu_check.json"
    report = gpu_check.main(["--tiny", "--repeats", "1", "--out", str(out)])
    assert json.loads(out.read_text()) == report and report["mode"] == "cpu-tiny"
    rows = {r["row"]: r for r in report["rows"]}
    assert set(rows) == {
        "latency_bf16", "train_step", "loader", "supply_demand", "fast_dev_run", "ddp", "jpeg_decode"
    }
    steps = [r for r in report["rows"] if r["row"] == "train_step"]
    assert [(r["batch"], r["precision"]) for r in steps] == [(2, "bf16-mixed"), (4, "bf16-mixed")]
    assert rows["loader"]["samples_per_s"] > 0
    ratio = rows["supply_demand"]
    expected = ratio["loader_samples_per_s"] / ratio["gpu_samples_per_s"]
    assert math.isclose(ratio["ratio"], expected, rel_tol=0.05, abs_tol=0.01)
    assert rows["fast_dev_run"]["ok"], rows["fast_dev_run"].get("error")
    assert rows["ddp"] == {**rows["ddp"], "backend": "gloo", "processes": 2, "ok": True}
    assert "cpu-tiny" in capsys.readouterr().out


def test_jpeg_decode_row_on_the_cpu(gpu_check) -> None:
    row = gpu_check.jpeg_decode(gpu_check.TINY, False, 2)
    assert row["row"] == "jpeg_decode" and row["size"] == "256x144" and row["cpu_ms"] > 0
    assert row["nvjpeg_ms"] is None and row["max_diff"] is None  # nothing measured without CUDA
