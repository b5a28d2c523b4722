"""The decoded-frame cache: written once, read back equal, decoded again when the image changes."""

from __future__ import annotations

import os

import numpy as np
import pytest

from dotloc.data import DataWarning, DotDataModule
from dotloc.data import frame_cache as cache_module
from dotloc.data.frame_cache import FrameCache, frame_cache
from dotloc.data.images import read_image
from dotloc.errors import ConfigError
from tests.data.trees import write_jpeg, write_upcount


class CountingDecoder:
    def __init__(self) -> None:
        self.calls = 0

    def __call__(self, path):
        self.calls += 1
        return read_image(path)


def jpeg(path, seed: int):
    image = np.random.default_rng(seed).integers(0, 255, (24, 32, 3), dtype=np.uint8)
    write_jpeg(path, image)
    return path


def test_written_once_and_read_back_equal(tmp_path) -> None:
    image = jpeg(tmp_path / "a.jpg", 0)
    cache, decode = FrameCache(tmp_path / "cache", reserve_bytes=0), CountingDecoder()
    first = cache.read(image, decode)
    second = cache.read(image, decode)
    assert decode.calls == 1 and len(list((tmp_path / "cache").glob("*.npy"))) == 1
    np.testing.assert_array_equal(first, read_image(image))
    np.testing.assert_array_equal(second, first)
    assert second.dtype == np.uint8 and second.flags.writeable  # a plain array, not the map
    assert not list((tmp_path / "cache").glob("*.partial"))


def test_a_changed_image_is_decoded_again(tmp_path) -> None:
    image = jpeg(tmp_path / "a.jpg", 0)
    cache, decode = FrameCache(tmp_path / "cache", reserve_bytes=0), CountingDecoder()
    before = cache.read(image, decode)
    jpeg(image, 1)  # new content
    stat = image.stat()
    os.utime(image, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))  # and a new mtime
    after = cache.read(image, decode)
    assert decode.calls == 2 and not np.array_equal(before, after)
    np.testing.assert_array_equal(after, read_image(image))


def test_a_torn_entry_is_written_again(tmp_path) -> None:
    image = jpeg(tmp_path / "a.jpg", 0)
    cache, decode = FrameCache(tmp_path / "cache", reserve_bytes=0), CountingDecoder()
    cache.entry(image).parent.mkdir(parents=True)
    cache.entry(image).write_bytes(b"not an array")
    np.testing.assert_array_equal(cache.read(image, decode), read_image(image))
    assert decode.calls == 1
    cache.read(image, decode)
    assert decode.calls == 1


def test_no_write_without_free_space(tmp_path, monkeypatch) -> None:
    image = jpeg(tmp_path / "a.jpg", 0)
    monkeypatch.setattr(cache_module, "free_bytes", lambda path: 1000)
    cache, decode = FrameCache(tmp_path / "cache", reserve_bytes=0), CountingDecoder()
    with pytest.warns(DataWarning, match="frames are decoded without caching"):
        np.testing.assert_array_equal(cache.read(image, decode), read_image(image))
    cache.read(image, decode)  # warned once, decoded again
    assert decode.calls == 2 and not list((tmp_path / "cache").glob("*.npy"))


def test_data_module_option(tmp_path) -> None:
    assert frame_cache("none", None) is None
    with pytest.raises(ConfigError, match="data.cache"):
        frame_cache("float32", None)
    root = write_upcount(tmp_path / "u", {"train": {"0001": [[[5.0, 5.0]]] * 2}}, size=(64, 40))
    dm = DotDataModule(
        "upcount", root, (64, 48), (16, 12), batch_size=2, num_workers=0, frame_size=(64, 40),
        mosaic={"p": 0.0}, cache="uint8", cache_dir=tmp_path / "cache",
    )
    reader = dm.build_dataset("train").source
    reader.cache.reserve_bytes = 0
    raw = reader[1]
    assert len(list((tmp_path / "cache").glob("*.npy"))) == 1
    np.testing.assert_array_equal(reader[1]["image"], raw["image"])
