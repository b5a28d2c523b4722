"""LocalizationMetrics: same numbers as the numpy evaluator, exact under a simulated DDP."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from dotloc.errors import ConfigError, DataError
from dotloc.evaluation import (
    Frame,
    LocalizationMetrics,
    evaluate_lap,
    frame_count_errors,
    frame_match_counts,
)

KEYS = {
    "lmap",
    "ap@5",
    "ap@10",
    "ap@15",
    "ap@20",
    "f1@5",
    "precision@5",
    "recall@5",
    "mae",
    "rmse",
    "nmae",
    "n_images",
    "n_gt",
    "n_pred",
}


def flat(out: dict) -> dict:
    """compute()'s output with the per-threshold ``ap`` dict spread into ``ap/<t>`` keys."""
    rest = {k: v for k, v in out.items() if k != "ap"}
    return {**rest, **{f"ap/{t}": v for t, v in out.get("ap", {}).items()}}


def dataset(n: int = 9, seed: int = 0) -> list[dict]:
    """Samples with an index, a sequence and frame id, GT points and noisy predictions;
    sample 4 has no people, sample 6 no predictions."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        gt = rng.uniform(0, 300, (0 if k == 4 else int(rng.integers(1, 15)), 2))
        keep = gt[rng.random(len(gt)) < 0.8]
        xy = np.concatenate([keep + rng.normal(0, 3, keep.shape), rng.uniform(0, 300, (3, 2))])
        pred = np.column_stack([xy, rng.random(len(xy))])
        if k == 6:
            pred = np.zeros((0, 3))
        out.append({"index": k, "sequence": k // 3, "frame": k % 3, "gt": gt, "pred": pred})
    return out


def feed(metric: LocalizationMetrics, samples: list[dict], batch: int = 2) -> None:
    for s in range(0, len(samples), batch):
        chunk = samples[s : s + batch]
        metric.update(
            [torch.tensor(c["pred"], dtype=torch.float32) for c in chunk],
            [torch.tensor(c["gt"], dtype=torch.float32) for c in chunk],
            torch.tensor([c["sequence"] for c in chunk]),
            torch.tensor([c["frame"] for c in chunk]),
            torch.tensor([c["index"] for c in chunk]),
        )


def frames_of(samples: list[dict]) -> list[Frame]:
    # the metric stores float64 copies of the float32 tensors it is given
    f32 = lambda a: np.asarray(a, dtype=np.float32).astype(np.float64)
    return [Frame(c["sequence"], c["frame"], f32(c["gt"]), f32(c["pred"])) for c in samples]


def test_compute_matches_the_numpy_evaluator() -> None:
    samples = dataset()
    metric = LocalizationMetrics()
    feed(metric, samples)
    out = metric.compute()
    assert set(out) == KEYS | {"ap"} and all(isinstance(out[k], float) for k in KEYS)
    assert list(out["ap"]) == list(range(1, 26)) and out["ap"] == pytest.approx(
        evaluate_lap(frames_of(samples)).ap
    )
    frames = frames_of(samples)
    lap = evaluate_lap(frames)
    assert out["lmap"] == pytest.approx(lap.lmap)
    for t in (5, 10, 15, 20):
        assert out[f"ap@{t}"] == pytest.approx(lap.ap[t])
    f1 = frame_match_counts(frames, 5.0)
    assert out["f1@5"] == pytest.approx(f1.f1) and out["recall@5"] == pytest.approx(f1.recall)
    assert out["mae"] == pytest.approx(frame_count_errors(frames).mae)
    assert out["n_images"] == 9 and out["n_gt"] == sum(len(c["gt"]) for c in samples)
    assert out["n_pred"] == sum(len(c["pred"]) for c in samples)
    ap = metric.ap_per_threshold()
    assert list(ap) == list(range(1, 26)) and ap == pytest.approx(lap.ap)
    assert metric.report().lap.mode == "toolkit"


def test_compute_gives_only_floats_without_per_threshold() -> None:
    metric = LocalizationMetrics(per_threshold=False)
    feed(metric, dataset())
    out = metric.compute()
    assert set(out) == KEYS and all(isinstance(v, float) for v in out.values())


def test_strict_mode_is_a_constructor_argument() -> None:
    samples = dataset()
    metric = LocalizationMetrics(mode="strict")
    feed(metric, samples)
    assert metric.compute()["lmap"] == pytest.approx(
        evaluate_lap(frames_of(samples), mode="strict").lmap
    )
    with pytest.raises(ConfigError, match="mode"):
        LocalizationMetrics(mode="loose")


def test_repeated_indices_are_counted_once() -> None:
    samples = dataset()
    once, twice = LocalizationMetrics(), LocalizationMetrics()
    feed(once, samples)
    feed(twice, samples + samples[:3])
    assert flat(twice.compute()) == pytest.approx(flat(once.compute()), nan_ok=True)


def two_ranks(
    samples: list[dict], **rank0_kwargs: object
) -> tuple[LocalizationMetrics, LocalizationMetrics]:
    """As DistributedSampler(num_replicas=2, shuffle=False) splits 9 samples: rank 0 gets
    0, 2, 4, 6, 8 and rank 1 gets 1, 3, 5, 7 plus sample 0 again as padding."""
    rank0, rank1 = LocalizationMetrics(**rank0_kwargs), LocalizationMetrics()
    feed(rank0, [samples[k] for k in (0, 2, 4, 6, 8)])
    feed(rank1, [samples[k] for k in (1, 3, 5, 7, 0)])
    return rank0, rank1


def test_merged_ranks_equal_one_metric_fed_everything_once() -> None:
    samples = dataset()
    single = LocalizationMetrics()
    feed(single, samples)
    rank0, rank1 = two_ranks(samples)
    rank0.merge_state(rank1)
    assert flat(rank0.compute()) == pytest.approx(flat(single.compute()), nan_ok=True)


def test_merged_ranks_give_exactly_the_numbers_of_one_process() -> None:
    """No tolerance: the frames are scored in dataset-index order and every mean is an
    exactly rounded sum, so the gathered order of the ranks (and the CPU) cannot move a digit."""
    samples = dataset(n=25, seed=3)
    single = LocalizationMetrics()
    feed(single, samples)
    rank0, rank1 = LocalizationMetrics(), LocalizationMetrics()
    feed(rank0, samples[0::2])
    feed(rank1, samples[1::2] + samples[:1])  # the sampler's padding repeats sample 0
    rank1.merge_state(rank0)  # rank 1's samples first: another order than one process's
    assert [f.name for f in rank1.frames()] == [f"dataset index {k}" for k in range(25)]
    assert flat(rank1.compute()) == flat(single.compute())


class FakeGather:
    """Stands in for all_gather in torchmetrics' own sync: each state tensor of this rank is
    "gathered" with the matching state of the other rank, in the order torchmetrics visits
    the states (an empty state is torchmetrics' empty placeholder)."""

    def __init__(self) -> None:
        self.other: LocalizationMetrics | None = None
        self.queue: list[torch.Tensor] = []

    def __call__(self, tensor: torch.Tensor, group: object = None) -> list[torch.Tensor]:
        if not self.queue:
            self.queue = [
                torch.cat(getattr(self.other, name))
                if getattr(self.other, name)
                else torch.tensor([])
                for name in self.other._reductions
            ]
        return [tensor, self.queue.pop(0)]


def test_torchmetrics_sync_path_equals_one_metric_fed_everything_once() -> None:
    samples = dataset()
    single = LocalizationMetrics()
    feed(single, samples)
    gather = FakeGather()
    rank0, rank1 = two_ranks(samples, dist_sync_fn=gather, distributed_available_fn=lambda: True)
    gather.other = rank1
    synced = rank0.compute()  # torchmetrics syncs the states, computes, then unsyncs
    assert flat(synced) == pytest.approx(flat(single.compute()), nan_ok=True)
    assert synced["n_images"] == 9
    assert isinstance(rank0.pred_values, list)  # unsynced again afterwards


def test_empty_rank_and_empty_metric() -> None:
    samples = dataset()
    single = LocalizationMetrics()
    feed(single, samples)
    expected = single.compute()
    gather = FakeGather()
    busy = LocalizationMetrics(dist_sync_fn=gather, distributed_available_fn=lambda: True)
    feed(busy, samples)
    gather.other = LocalizationMetrics()  # a rank that received no samples
    assert flat(busy.compute()) == pytest.approx(flat(expected))
    with pytest.warns(UserWarning):
        empty = LocalizationMetrics().compute()
    assert empty["n_images"] == 0 and empty["lmap"] == 0.0 and math.isnan(empty["mae"])


def test_reset_clears_everything() -> None:
    metric = LocalizationMetrics()
    feed(metric, dataset())
    metric.compute()
    metric.reset()
    feed(metric, dataset()[:2])
    assert metric.compute()["n_images"] == 2


def test_frames_keep_image_sizes_when_given() -> None:
    metric = LocalizationMetrics()
    pred, gt = [torch.tensor([[1.0, 2.0, 0.9]])] * 2, [torch.tensor([[1.0, 2.0]])] * 2
    ids = torch.tensor([0, 1])
    metric.update(pred, gt, ids, ids, ids, torch.tensor([[512, 288], [640, 360]]))
    metric.update(pred[:1], gt[:1], ids[:1], ids[:1] + 5, ids[:1] + 2)  # sizes unknown
    assert [f.image_size for f in metric.frames()] == [(512, 288), (640, 360), None]


def test_bad_updates_raise_data_error() -> None:
    metric = LocalizationMetrics()
    one = torch.tensor([0])
    with pytest.raises(DataError, match="ground-truth sets"):
        metric.update([torch.zeros(0, 3)], [], one, one, one)
    with pytest.raises(DataError, match="shape"):
        metric.update([torch.zeros(4, 2)], [torch.zeros(0, 2)], one, one, one)
    with pytest.raises(DataError, match="NaN or inf"):
        metric.update(
            [torch.tensor([[1.0, float("nan"), 0.5]])], [torch.zeros(0, 2)], one, one, one
        )
    with pytest.raises(DataError, match="index holds 2 values"):
        metric.update([torch.zeros(0, 3)], [torch.zeros(0, 2)], one, one, torch.tensor([0, 1]))
    with pytest.raises(DataError, match="integer ids"):
        metric.update([torch.zeros(0, 3)], [torch.zeros(0, 2)], torch.tensor([0.5]), one, one)
