"""Mosaic: counts add up, points stay in bounds and on their pixels; the Dataset wrapper."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dotloc.data.mosaic import MosaicConfig, MosaicDataset, mosaic
from dotloc.errors import ConfigError, DataError


def every_pixel(width: int, height: int, value: int) -> tuple[np.ndarray, np.ndarray]:
    """A flat image of ``value`` with a point on every pixel."""
    ys, xs = np.mgrid[0:height, 0:width]
    points = np.stack([xs.ravel(), ys.ravel()], axis=1).astype(np.float32)
    return np.full((height, width, 3), value, np.uint8), points


def test_points_on_every_pixel_add_up_exactly() -> None:
    frames = [every_pixel(40, 30, v) for v in (10, 20, 30, 40)]
    rng = np.random.default_rng(0)
    for _ in range(20):
        image, points = mosaic(frames, (40, 30), rng)
        assert image.shape == (30, 40, 3)
        assert len(points) == 40 * 30  # one point per output pixel, none lost, none doubled
        assert len({(x, y) for x, y in points.tolist()}) == 40 * 30
        assert points.min() >= 0 and points[:, 0].max() <= 39 and points[:, 1].max() <= 29


def test_split_point_range_and_sparse_counts() -> None:
    rng = np.random.default_rng(1)
    frames = []
    for v in range(4):
        points = rng.uniform(0, [99, 59], (50, 2)).astype(np.float32)
        image = np.zeros((60, 100, 3), np.uint8)
        image[..., 0] = 50 * (v + 1)  # the source of each output pixel
        frames.append((image, points))
    for _ in range(50):
        image, points = mosaic(frames, (100, 60), rng)
        top_left = image[0, 0, 0]
        split_x = int(np.argmax(image[0, :, 0] != top_left))
        split_y = int(np.argmax(image[:, 0, 0] != top_left))
        assert 30 <= split_x < 70 and 18 <= split_y < 42
        assert 0 < len(points) <= 200
        assert points.min() >= 0 and points[:, 0].max() <= 99 and points[:, 1].max() <= 59


def test_smaller_frames_are_padded_and_keep_their_points() -> None:
    small = every_pixel(10, 8, 99)
    big = every_pixel(64, 48, 1)
    image, points = mosaic([small, big, big, big], (64, 48), np.random.default_rng(2))
    replay = np.random.default_rng(2)  # the split point is the first draw, in x then y
    split_x, split_y = int(replay.integers(19, 44)), int(replay.integers(14, 33))
    quadrant = image[:split_y, :split_x, 0].copy()
    assert (quadrant[:8, :10] == 99).all()
    quadrant[:8, :10] = 0
    assert (quadrant == 0).all()  # the rest of the small frame's quadrant is black
    assert (image[split_y:, :, 0] == 1).all() and (image[:, split_x:, 0] == 1).all()
    cols, rows = points[:, 0].astype(int), points[:, 1].astype(int)
    assert (image[rows, cols, 0] != 0).all()  # no point on the black padding
    assert len(points) == 64 * 48 - int((image[..., 0] == 0).sum())


class Frames:
    """A stand-in reader: raw samples of flat images, each with points on every pixel."""

    name = "frames"

    def __init__(self, n: int, broken: set[int] = frozenset()) -> None:
        self.n, self.broken, self.calls = n, broken, []

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, index: int) -> dict:
        self.calls.append(index)
        if index in self.broken:
            raise DataError(f"frame {index} is broken")
        image, points = every_pixel(32, 24, 10 + index)
        return {
            "image": image,
            "points": points,
            "altitude": 50.0,
            "sequence": "s",
            "sequence_id": 0,
            "frame": index,
            "stem": f"f{index}",
            "orig_size": (32, 24),
            "scale": (1.0, 1.0),
            "index": index,
            "path": f"f{index}.jpg",
        }


def test_wrapper_probability_identity_and_partners() -> None:
    source = Frames(6)
    always = MosaicDataset(source, MosaicConfig(p=1.0))
    sample = always[2]
    assert sample["index"] == 2 and sample["stem"] == "f2" and math.isnan(sample["altitude"])
    assert len(sample["points"]) == 32 * 24
    assert len(set(source.calls)) == 4  # the base and 3 distinct others
    never = MosaicDataset(Frames(6), MosaicConfig(p=0.0))
    assert never[2]["altitude"] == 50.0 and (never[2]["image"] == 12).all()


def test_wrapper_is_seeded_by_torch() -> None:
    import torch

    torch.manual_seed(3)
    a = MosaicDataset(Frames(8), MosaicConfig(p=0.5))
    first = [a[i]["image"].sum() for i in range(8)]
    torch.manual_seed(3)
    b = MosaicDataset(Frames(8), MosaicConfig(p=0.5))
    assert first == [b[i]["image"].sum() for i in range(8)]


def test_broken_partner_raise_or_skip() -> None:
    with pytest.raises(DataError, match="broken"):
        for i in range(5):
            MosaicDataset(Frames(5, broken={4}), MosaicConfig(p=1.0))[i]
    skipping = MosaicDataset(Frames(5, broken={4}), MosaicConfig(p=1.0), on_error="skip")
    with pytest.warns(UserWarning, match="mosaic partner 4 skipped"):
        samples = [skipping[i] for i in range(4) for _ in range(3)]
    assert all(len(s["points"]) == 32 * 24 for s in samples)
    assert skipping.issues.counts()["skipped"] >= 1


def test_config_validation() -> None:
    assert MosaicConfig.from_mapping({"p": 0.5, "split_range": [0.4, 0.6]}).split_range == (
        0.4,
        0.6,
    )
    with pytest.raises(ConfigError, match="data.mosaic.p"):
        MosaicConfig(p=2)
    with pytest.raises(ConfigError, match="unknown option"):
        MosaicConfig.from_mapping({"prob": 0.5})


def batch_dataset(n: int, p: float = 1.0, partners: str = "batch"):
    from dotloc.data.pipeline import DotDataset

    source = Frames(n)
    mosaics = MosaicDataset(source, MosaicConfig(p=p, partners=partners))
    return source, DotDataset(mosaics, (32, 24), train=True)


def frames_in(sample: dict) -> set[int]:
    """The frames a sample's pixels come from (frame i is flat at 10 + i)."""
    return {int(v) - 10 for v in np.unique(np.asarray(sample["image"]))}


def assert_partner_counts(per_epoch: np.ndarray, whole: float, p: float) -> None:
    """Each frame a partner 3 p times an epoch on average, none left out or favoured, and a
    share 1 - p of the samples whole."""
    assert abs(per_epoch.mean() - 3 * p) < 0.1
    assert per_epoch.min() > 1.0 and per_epoch.max() < 4.0
    assert abs(whole - (1 - p)) < 0.05


def test_batch_partners_decode_each_frame_once() -> None:
    source, dataset = batch_dataset(20)
    batch = [3, 7, 11, 15, 19, 0]
    samples = dataset.__getitems__(batch)
    assert sorted(source.calls) == sorted(batch)  # one decode a sample, no partner decodes
    for index, sample in zip(batch, samples):
        used = frames_in(sample)
        assert index in used and len(used) == 4 and used <= set(batch)
        assert sample["index"] == index and len(sample["points"]) == 32 * 24
        xy = sample["points"].numpy().astype(int)
        assert len({(x, y) for x, y in xy}) == 32 * 24  # every pixel's point, once
    again = dataset.__getitems__(batch)
    assert all(np.array_equal(a["image"], b["image"]) for a, b in zip(samples, again))


def test_batch_partners_fall_back_on_small_batches_and_dataset_mode() -> None:
    source, dataset = batch_dataset(20)
    dataset.__getitems__([1, 2, 3])  # fewer than four: partners from the whole set
    assert len(source.calls) == 3 * 4
    source, dataset = batch_dataset(20, partners="dataset")
    samples = dataset.__getitems__([1, 2, 3, 4, 5])
    assert len(source.calls) == 5 * 4
    assert any(not frames_in(s) <= {1, 2, 3, 4, 5} for s in samples)


def test_batch_partner_distribution() -> None:
    """Each frame serves as a partner 3 p times per epoch on average, as with dataset partners,
    and never in its own mosaic; p 0.8 leaves a fifth of the samples whole."""
    n, size, epochs, p = 40, 8, 25, 0.8
    _, dataset = batch_dataset(n, p=p)
    uses = np.zeros(n)
    whole = 0
    for epoch in range(epochs):
        dataset.set_epoch(epoch)
        order = np.random.default_rng(epoch).permutation(n)
        for start in range(0, n, size):
            batch = [int(i) for i in order[start : start + size]]
            for index, sample in zip(batch, dataset.__getitems__(batch)):
                used = frames_in(sample)
                whole += used == {index}
                for other in used - {index}:
                    uses[other] += 1
    assert_partner_counts(uses / epochs, whole / (n * epochs), p)


def test_partners_option_is_checked() -> None:
    assert MosaicConfig.from_mapping({"partners": "batch"}).partners == "batch"
    assert MosaicConfig.from_mapping({"partners": "recent", "recent_frames": 8}).recent_frames == 8
    with pytest.raises(ConfigError, match="data.mosaic.partners"):
        MosaicConfig(partners="buffer")
    for bad in (2, 4.5, "many", True):
        with pytest.raises(ConfigError, match="data.mosaic.recent_frames"):
            MosaicConfig(partners="recent", recent_frames=bad)


def recent_dataset(n: int, p: float = 1.0, frames: int = 6):
    source = Frames(n)
    return source, MosaicDataset(source, MosaicConfig(p=p, partners="recent", recent_frames=frames))


def test_recent_partners_decode_each_frame_once_and_come_from_the_buffer() -> None:
    source, dataset = recent_dataset(30, frames=6)
    order = [int(i) for i in np.random.default_rng(0).permutation(30)]
    for position, index in enumerate(order):
        sample = dataset[index]
        used = frames_in(sample)
        assert index in used and len(used) == 4  # its own quadrant and three distinct partners
        if position >= 6:
            assert used - {index} <= set(order[position - 6 : position])
        assert len(sample["points"]) == 32 * 24  # every pixel's point, once
    # until the buffer holds its 6 frames, partners are decoded; then one decode a sample
    assert len(source.calls) == 6 * 4 + 24
    assert sorted(source.calls[-24:]) == sorted(order[6:])


def test_recent_buffer_is_bounded_read_only_and_carries_over_epochs() -> None:
    source, dataset = recent_dataset(12, frames=4)
    for index in range(10):
        dataset[index]
    assert [i for i, _ in dataset._recent] == [6, 7, 8, 9]
    kept = dataset._recent[0][1]["image"]
    with pytest.raises(ValueError, match="read-only"):
        kept[0, 0, 0] = 0
    dataset.set_epoch(1)
    calls = len(source.calls)
    used = frames_in(dataset[10])
    assert len(source.calls) - calls == 1  # the buffer is full: one decode, no partner decodes
    assert used - {10} <= {6, 7, 8, 9}
    assert [i for i, _ in dataset._recent] == [7, 8, 9, 10]


def test_recent_mosaics_are_reproducible() -> None:
    import torch

    def images() -> list[np.ndarray]:
        torch.manual_seed(5)
        _, dataset = recent_dataset(16, p=0.8)
        return [dataset[i]["image"] for i in np.random.default_rng(1).permutation(16)]

    assert all(np.array_equal(a, b) for a, b in zip(images(), images()))


def test_recent_partner_distribution() -> None:
    """As with dataset partners, each frame is a partner about 3 p times an epoch, never in
    its own mosaic, and a fifth of the samples stay whole at p 0.8, with a buffer half the
    epoch long. (Each load has the same chances: it is in the buffer for the next W samples,
    which draw only from a full buffer; the first test checks both.)"""
    n, epochs, p = 40, 25, 0.8
    _, dataset = recent_dataset(n, p=p, frames=20)
    uses = np.zeros(n)
    whole = 0
    for epoch in range(epochs):
        dataset.set_epoch(epoch)
        for index in np.random.default_rng(epoch).permutation(n):
            used = frames_in(dataset[int(index)])
            whole += used == {int(index)}
            for other in used - {int(index)}:
                uses[other] += 1
    assert_partner_counts(uses / epochs, whole / (n * epochs), p)


def test_recent_partners_in_loader_workers_come_from_the_same_worker() -> None:
    """Batch b goes to worker b mod num_workers; its mosaics' partners are frames that worker
    loaded earlier in the epoch (once its buffer is full)."""
    import torch

    from dotloc.data import collate_samples
    from dotloc.data.pipeline import DotDataset

    _, mosaics = recent_dataset(24, frames=8)
    dataset = DotDataset(mosaics, (32, 24), train=True)
    loader = torch.utils.data.DataLoader(
        dataset, batch_size=4, num_workers=2, collate_fn=collate_samples
    )
    seen: dict[int, list[int]] = {0: [], 1: []}
    for b, batch in enumerate(loader):
        worker = b % 2
        for k, index in enumerate(batch["index"].tolist()):
            used = {int(v) - 10 for v in np.unique(batch["image"][k].numpy())}
            assert index in used and len(used) == 4
            if len(seen[worker]) >= 8:
                assert used - {index} <= set(seen[worker][-8:])
            seen[worker].append(index)
    assert sorted(seen[0] + seen[1]) == list(range(24))
