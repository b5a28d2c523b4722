"""The synthetic stream: fresh training frames every epoch, reproducible, grouped per worker."""

from __future__ import annotations

import numpy as np
import pytest

from dotloc.data.mosaic import MosaicConfig, MosaicDataset
from dotloc.data.stream import (
    FIRST_INDEX,
    StreamOptions,
    StreamSampler,
    SyntheticStream,
    stream_seed,
)
from dotloc.data.synthetic.config import SyntheticConfig
from dotloc.data.synthetic.families import parse_names
from dotloc.data.synthetic.sequence import plan_sequences
from dotloc.errors import ConfigError
from tests.conftest import compose_train, tiny_overrides

SMALL = SyntheticConfig(image_size=(96, 64), seed=3)
OPTIONS = StreamOptions(sequences=6, frames=3, group=2, flight_fraction=0.5, flight_length=5)


def stream(run_seed: int = 42, options: StreamOptions = OPTIONS, **kw) -> SyntheticStream:
    return SyntheticStream(SMALL, options, run_seed=run_seed, **kw)


def same(a: dict, b: dict) -> bool:
    return np.array_equal(a["image"], b["image"]) and np.array_equal(a["points"], b["points"])


def test_a_sample_is_a_function_of_seeds_epoch_and_index_alone():
    first, second = stream(), stream()
    forward = [first[i] for i in range(len(first))]
    backward = [second[i] for i in reversed(range(len(second)))][::-1]  # other order, cold caches
    assert all(same(a, b) for a, b in zip(forward, backward))
    assert forward[4]["image"].shape == (64, 96, 3) and forward[4]["image"].dtype == np.uint8
    assert forward[4]["points"].dtype == np.float32 and forward[4]["points"].shape[1] == 2


def test_every_epoch_renders_new_frames_and_a_resumed_epoch_the_same_ones():
    data = stream()
    epoch0 = [data[i] for i in range(len(data))]
    data.set_epoch(1)
    epoch1 = [data[i] for i in range(len(data))]
    assert not any(same(a, b) for a, b in zip(epoch0, epoch1))
    resumed = stream()  # a new process that starts at epoch 1
    resumed.set_epoch(1)
    assert all(same(resumed[i], epoch1[i]) for i in range(len(resumed)))
    assert epoch1[0]["sequence"] == "e0001s0000"


def test_the_run_seed_changes_the_frames():
    assert not same(stream(42)[0], stream(7)[0])
    assert stream_seed(3, 42) != stream_seed(3, 7) != stream_seed(4, 7)


def test_stream_sequences_never_share_a_random_stream_with_a_set_or_a_flight():
    data = stream()
    numbers = {data.sequence(s, e).plan.index for e in range(3) for s in range(6)}
    assert min(numbers) == FIRST_INDEX and len(numbers) == 18
    fixed = {p.index for p in plan_sequences(SyntheticConfig())}  # every set numbers from 1
    assert max(fixed) < FIRST_INDEX


def test_training_families_only_never_the_held_out_ones():
    data = stream(options=StreamOptions(sequences=60, frames=1, group=4))
    held = parse_names("held_out", SMALL.held_out)
    for slot in range(60):
        for factor, family in data.sequence(slot).plan.families:
            assert family not in held[factor], (slot, factor, family)


def test_flight_segments_pick_sorted_frames_of_a_longer_flight():
    data = stream(options=StreamOptions(sequences=40, frames=3, flight_length=9, group=4))
    sequences = [data.sequence(s) for s in range(40)]
    flights = [q for q in sequences if q.flight]
    assert 0 < len(flights) < 40  # flight_fraction 0.25
    for q in flights:
        assert q.plan.n_frames == 9 and len(set(q.frames)) == 3
        assert list(q.frames) == sorted(q.frames) and max(q.frames) < 9
    assert all(q.frames == (0, 1, 2) and q.plan.n_frames == 3 for q in sequences if not q.flight)


def test_options_are_checked_with_the_option_named():
    with pytest.raises(ConfigError, match="data.stream.flight_length=2"):
        StreamOptions(frames=3, flight_length=2)
    with pytest.raises(ConfigError, match=r"data.stream: unknown option\(s\) \['sequence'\]"):
        StreamOptions.from_mapping({"sequence": 3})
    with pytest.raises(ConfigError, match="data.stream.group"):
        StreamOptions(group=0)
    with pytest.raises(ConfigError, match="data.stream.empty_fraction"):
        StreamOptions(empty_fraction=1.5)
    with pytest.raises(ConfigError, match=r"data.stream.hard_negatives: in 0..10 \(0 = none\), got -1"):
        StreamOptions(hard_negatives=-1)
    with pytest.raises(ConfigError, match="data.stream.hard_negatives"):
        StreamOptions(hard_negatives=True)


def test_hard_negatives_change_the_frames_not_the_people():
    options = StreamOptions(sequences=2, frames=1, group=2, flight_fraction=0.0)
    hard = StreamOptions(sequences=2, frames=1, group=2, flight_fraction=0.0, hard_negatives=3.0)
    plain, extra = stream(options=options), stream(options=hard)
    assert not np.array_equal(plain[0]["image"], extra[0]["image"])
    # the same sequence (altitude, crowd size, families): only the ground's things differ
    assert plain.sequence(0).plan == extra.sequence(0).plan
    assert extra[0]["points"].shape[1] == 2 and len(extra[0]["points"]) > 0


def test_sampler_gives_each_worker_its_own_groups_one_frame_of_each_sequence_a_batch():
    data = stream(options=StreamOptions(sequences=8, frames=3, group=2))
    sampler = StreamSampler(data, data, seed=5, epoch=0, batch_size=2, workers=2)
    order = list(sampler)
    assert sorted(order) == list(range(len(data)))  # every frame once
    batches = [order[i : i + 2] for i in range(0, len(order), 2)]
    lanes: dict[int, set[int]] = {0: set(), 1: set()}
    for j, batch in enumerate(batches):
        groups = {data.group_of(i) for i in batch}
        assert len(groups) == 1  # a batch: one group
        assert len({i // 3 for i in batch}) == 2  # two sequences, one frame of each
        lanes[j % 2] |= groups
    assert lanes[0] and lanes[1] and not lanes[0] & lanes[1]  # a worker renders its own groups
    sampler.set_epoch(1)
    assert list(sampler) != order and sorted(sampler) == list(range(len(data)))


def test_sampler_shares_groups_between_ranks_with_equal_lengths():
    data = stream(options=StreamOptions(sequences=6, frames=2, group=2))  # 3 groups, 2 ranks
    ranks = []
    for rank in (0, 1):
        sampler = StreamSampler(data, data, seed=5, batch_size=2, workers=1)
        sampler.num_replicas, sampler.rank = 2, rank
        ranks.append(list(sampler))
    assert len(ranks[0]) == len(ranks[1]) == 8  # the rank with one group repeats its frames
    assert set(ranks[0]) | set(ranks[1]) == set(range(12))
    assert not {data.group_of(i) for i in ranks[0]} & {data.group_of(i) for i in ranks[1]}


def test_mosaic_partners_come_from_the_samples_group():
    data = stream(options=StreamOptions(sequences=6, frames=3, group=2))
    assert data.partner_pool(7).tolist() == [6, 8, 9, 10, 11]
    seen: list[int] = []
    original = data.__getitem__

    class Recording(SyntheticStream):
        def __getitem__(self, index):
            seen.append(int(index))
            return original(index)

    data.__class__ = Recording
    mosaic = MosaicDataset(data, MosaicConfig(p=1.0))
    mosaic[7]
    assert seen[0] == 7 and len(seen) == 4
    assert all(6 <= i <= 11 and i != 7 for i in seen[1:])


def test_limit_keeps_the_first_samples():
    assert len(stream(limit=4)) == 4
    with pytest.raises(IndexError, match="outside 0..3"):
        stream(limit=4)[4]


def test_data_synthetic_stream_trains_on_the_stream_and_tests_on_the_files(tiny_data, tmp_path):
    from hydra.utils import instantiate

    overrides = tiny_overrides(tiny_data, tmp_path / "run")
    overrides[0] = "data=synthetic_stream"
    overrides += ["data.stream.sequences=2", "data.stream.frames=2", "data.stream.group=2"]
    cfg = compose_train(overrides, tmp_path / "run")
    module = instantiate(cfg.data)
    module.setup("fit")
    loader = module.train_dataloader()
    assert type(loader.sampler).__name__ == "StreamSampler"
    batch = next(iter(loader))
    assert batch["image"].shape[0] == 2 and batch["sequence_name"][0].startswith("e0000s")
    assert module.datasets["val"].source.name.startswith("synthetic")
    loader.sampler.set_epoch(3)  # what Lightning calls each epoch: it reaches the stream
    stream = module.datasets["train"].source.source
    assert stream.epoch == 3 and next(iter(loader))["sequence_name"][0].startswith("e0003s")
    assert len(module.datasets["val"]) == 2  # the tiny set's validation files


def test_data_stream_is_refused_for_real_datasets(tmp_path):
    from dotloc.data.datamodule import DotDataModule

    with pytest.raises(ConfigError, match="data.stream: fresh frames are rendered for the synthetic"):
        DotDataModule("upcount", tmp_path, (64, 64), (16, 16), stream={"sequences": 2})
