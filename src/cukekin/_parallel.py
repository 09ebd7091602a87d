"""Chunked, threaded evaluation of row-wise array kernels.

numpy releases the GIL inside its loops, so a kernel that works on a chunk of
a few thousand rows at a time runs on several cores from a thread pool: the
chunks stay in cache and the Python overhead between ufunc calls is paid once
per chunk, not per row.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

__all__ = ["CHUNK", "THREAD_CHUNK", "for_each_chunk", "workers"]

CHUNK = 8192
"""Rows per chunk on one thread: 64 KiB per float64 column, the working set of
a kernel stays in L2."""

THREAD_CHUNK = 65536
"""Rows per chunk when threads share the work. Every ufunc call takes the GIL
for a moment, and a thread that finds it taken sleeps; on the 2-core VMs we
measure on, the wake-up costs tens of microseconds.
Longer calls make those collisions rare; the L2 misses cost less than that."""

_pool: ThreadPoolExecutor | None = None
_lock = threading.Lock()


def workers() -> int:
    """Threads used for large batches: the usable cores, at most 8."""
    try:
        count = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        count = os.cpu_count() or 1
    return max(1, min(count, 8))


def _get_pool() -> ThreadPoolExecutor:
    global _pool
    with _lock:
        if _pool is None:
            _pool = ThreadPoolExecutor(workers(), thread_name_prefix="cukekin")
        return _pool


def for_each_chunk(
    rows: int,
    kernel: Callable[[int, int], None],
    chunk: int = CHUNK,
    thread_chunk: int = THREAD_CHUNK,
) -> None:
    """Call ``kernel(start, stop)`` over ``range(rows)`` in chunks.

    Batches of more than ``thread_chunk`` rows are split into one span per
    worker thread, each done in chunks of ``thread_chunk``; smaller ones run
    on the calling thread in chunks of ``chunk``. The kernel writes into
    preallocated outputs, disjoint per chunk.

    Args:
        rows: Number of rows to cover.
        kernel: Function of a half-open row range; must be thread-safe for
            disjoint ranges.
        chunk: Rows per chunk on one thread.
        thread_chunk: Rows per chunk on the pool.
    """
    if (
        rows <= thread_chunk
        or workers() == 1
        or threading.current_thread().name.startswith("cukekin")
    ):
        for start in range(0, rows, chunk):
            kernel(start, min(start + chunk, rows))
        return
    n_workers = workers()
    # One contiguous span per worker, processed chunk by chunk inside it.
    bounds = [rows * k // n_workers for k in range(n_workers + 1)]

    def span(lo: int, hi: int) -> None:
        for start in range(lo, hi, thread_chunk):
            kernel(start, min(start + thread_chunk, hi))

    futures = [_get_pool().submit(span, bounds[k], bounds[k + 1]) for k in range(n_workers)]
    for future in futures:
        future.result()
