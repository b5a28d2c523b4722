"""Reading ahead while the model runs: decoding images and video frames in threads.

JPEG / PNG decoding (simplejpeg, OpenCV) and OpenCV's video decoding release the GIL, so plain
threads overlap them with inference without the cost of worker processes. Both helpers keep
the order of their input, hold at most a few items ahead, and re-raise a worker's exception
(a :class:`~dotloc.errors.DataError` naming an unreadable file, say) in the consumer unchanged.
"""

from __future__ import annotations

import queue
import threading
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")

_DONE = object()


def threaded_map(
    fn: Callable[[T], R], items: Iterable[T], workers: int = 2, ahead: int | None = None
) -> Iterator[R]:
    """``map(fn, items)`` computed by ``workers`` threads, at most ``ahead`` results early.

    ``workers=0`` maps in the calling thread. ``ahead`` defaults to ``2 * workers``.
    """
    if workers <= 0:
        yield from map(fn, items)
        return
    ahead = max(1, ahead if ahead is not None else 2 * workers)
    pending: deque[Future[R]] = deque()
    source = iter(items)
    with ThreadPoolExecutor(max_workers=workers, thread_name_prefix="dotloc-read") as pool:
        try:
            for item in source:
                pending.append(pool.submit(fn, item))
                if len(pending) >= ahead:
                    yield pending.popleft().result()
            while pending:
                yield pending.popleft().result()
        finally:
            for future in pending:
                future.cancel()


def background(items: Iterable[T], depth: int = 4) -> Iterator[T]:
    """Iterate ``items`` in a background thread, ``depth`` items ahead of the consumer.

    The source iterator is advanced and closed in that thread (so a video reader releases its
    file there); stopping the consumer early stops the thread.
    """
    buffer: queue.Queue = queue.Queue(maxsize=max(1, depth))
    stop = threading.Event()

    def put(entry: object) -> bool:
        while not stop.is_set():
            try:
                buffer.put(entry, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def produce() -> None:
        source = iter(items)
        try:
            for item in source:
                if not put((item, None)):
                    break
            else:
                put((_DONE, None))
        except Exception as err:  # noqa: BLE001 (handed to the consumer, raised there)
            put((_DONE, err))
        finally:
            close = getattr(source, "close", None)
            if close is not None:
                close()

    thread = threading.Thread(target=produce, name="dotloc-prefetch", daemon=True)
    thread.start()
    try:
        while True:
            item, error = buffer.get()
            if error is not None:
                raise error
            if item is _DONE:
                return
            yield item
    finally:
        stop.set()
        thread.join()
