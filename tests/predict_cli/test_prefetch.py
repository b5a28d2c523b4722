"""Reading ahead in threads: order kept, errors re-raised, sources closed when stopped early."""

from __future__ import annotations

import pytest

from dotloc.errors import DataError
from dotloc.inference.prefetch import background, threaded_map


def test_threaded_map_keeps_order_and_reraises_the_workers_error() -> None:
    assert list(threaded_map(lambda i: i * i, range(20), workers=3)) == [i * i for i in range(20)]
    assert list(threaded_map(str, [1, 2], workers=0)) == ["1", "2"]

    def read(i: int) -> int:
        if i == 5:
            raise DataError("image 5.jpg is corrupt")
        return i

    got = []
    with pytest.raises(DataError, match="5.jpg"):
        for value in threaded_map(read, range(10), workers=2):
            got.append(value)  # noqa: PERF402 (the loop is what stops at the error)
    assert got == [0, 1, 2, 3, 4]


def test_background_iterates_in_order_and_closes_its_source_when_stopped() -> None:
    closed = []

    def frames():
        try:
            yield from range(1000)
        finally:
            closed.append(True)

    assert list(background(range(7), depth=2)) == list(range(7))
    reader = background(frames(), depth=3)
    assert [next(reader) for _ in range(4)] == [0, 1, 2, 3]
    reader.close()
    assert closed == [True]

    def failing():
        yield 1
        raise DataError("video broken.mp4: frame 2 cannot be decoded")

    with pytest.raises(DataError, match="broken.mp4"):
        list(background(failing()))
