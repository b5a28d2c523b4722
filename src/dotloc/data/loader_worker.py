"""What every loader worker does when it starts.

1. Lightning's worker seeding (``seed_everything(workers=True)`` sets ``PL_SEED_WORKERS``),
   which Lightning adds itself only to loaders without a ``worker_init_fn``.
2. Freed frames stay in the worker's heap (glibc ``mallopt``): a 4K frame is 25 MB, a sample
   allocates several (decode, mosaic, warp, pad), and by default glibc returns such blocks to
   the system and page-faults them in again, zeroed, for the next sample. Kept, the next
   sample reuses them: the worker's memory stays at its peak instead of going up and down,
   and one worker prepared a sample of the default 4K recipe in 227 ms instead of 268 ms
   (``benchmarks/bench_data.py`` with and without ``--no-keep-memory``, 2 AMD EPYC cores).
   Elsewhere than glibc (macOS, musl) nothing is changed.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import platform

from lightning.fabric.utilities.seed import pl_worker_init_function

_M_TRIM_THRESHOLD = -1  # glibc's mallopt parameters (malloc.h)
_M_MMAP_THRESHOLD = -3
#: Blocks up to this size come from the heap, and free heap up to it is kept.
KEEP_BYTES = 1 << 30


def keep_freed_memory(limit: int = KEEP_BYTES) -> bool:
    """Make glibc serve blocks up to ``limit`` bytes from the heap and keep up to ``limit``
    bytes of it once freed, for this process. Returns whether it was applied (False where
    the C library is not glibc)."""
    if platform.system() != "Linux" or platform.libc_ver()[0] != "glibc":
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    return bool(mallopt(_M_MMAP_THRESHOLD, int(limit))) and bool(
        mallopt(_M_TRIM_THRESHOLD, int(limit))
    )


def init_worker(worker_id: int, rank: int = 0) -> None:
    """``worker_init_fn`` of the data module's loaders (see the module docstring)."""
    if int(os.environ.get("PL_SEED_WORKERS", 0)):
        pl_worker_init_function(worker_id, rank=rank)
    keep_freed_memory()
