"""Chunked, threaded evaluation of row-wise array kernels (fork-safe).

numpy releases the GIL inside its loops, so a kernel that works on a chunk of
a few thousand rows at a time runs on several cores: the chunks stay in cache
and the Python overhead between ufunc calls is paid once per chunk, not per
row. (The FK, Jacobian and trajectory kernels are compiled and thread
themselves; this serves the numpy kernels that remain.)

Fork safety: the threads are started for one call and joined before it
returns, as in the compiled core's ``parallel_for``. There is no pool, so a
child made by ``fork()`` (multiprocessing's default on Linux) inherits no
half-dead workers to wait for, and each wait is for a thread of this call that
is running or done: none is unbounded. ``os.register_at_fork`` resets the
cached worker count in a child, whose affinity may differ.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable

__all__ = ["CHUNK", "THREAD_CHUNK", "for_each_chunk", "workers"]

CHUNK = 8192
"""Rows per chunk on one thread: 64 KiB per float64 column, the working set of
a kernel stays in L2."""

THREAD_CHUNK = 65536
"""Rows per chunk when threads share the work. Every ufunc call takes the GIL
for a moment, and a thread that finds it taken sleeps; on the 2-core VMs we
measure on, the wake-up costs tens of microseconds.
Longer calls make those collisions rare; the L2 misses cost less than that."""

_WORKER_PREFIX = "cukekin"
_workers: int | None = None


def _reset_after_fork() -> None:
    global _workers
    _workers = None


os.register_at_fork(after_in_child=_reset_after_fork)


def workers() -> int:
    """Threads used for large batches: the usable cores, at most 8."""
    global _workers
    if _workers is None:
        try:
            count = len(os.sched_getaffinity(0))
        except AttributeError:  # pragma: no cover - not on Linux
            count = os.cpu_count() or 1
        _workers = max(1, min(count, 8))
    return _workers


def for_each_chunk(
    rows: int,
    kernel: Callable[[int, int], None],
    chunk: int = CHUNK,
    thread_chunk: int = THREAD_CHUNK,
) -> None:
    """Call ``kernel(start, stop)`` over ``range(rows)`` in chunks.

    Batches of more than ``thread_chunk`` rows are split into one span per
    worker, each done in chunks of ``thread_chunk``: the calling thread takes
    the first span, threads started for this call the others, and all are
    joined before it returns (an exception in any span is re-raised here).
    Smaller batches run on the calling thread in chunks of ``chunk``. The
    kernel writes into preallocated outputs, disjoint per chunk.

    Args:
        rows: Number of rows to cover.
        kernel: Function of a half-open row range; must be thread-safe for
            disjoint ranges.
        chunk: Rows per chunk on one thread.
        thread_chunk: Rows per chunk when threads share the work.
    """
    n_workers = workers()
    if (
        rows <= thread_chunk
        or n_workers == 1
        or threading.current_thread().name.startswith(_WORKER_PREFIX)
    ):
        for start in range(0, rows, chunk):
            kernel(start, min(start + chunk, rows))
        return
    bounds = [rows * k // n_workers for k in range(n_workers + 1)]
    errors: list[BaseException] = []

    def span(lo: int, hi: int) -> None:
        try:
            for start in range(lo, hi, thread_chunk):
                kernel(start, min(start + thread_chunk, hi))
        except BaseException as exc:  # re-raised by the caller after the join
            errors.append(exc)

    threads = [
        threading.Thread(
            target=span, args=(bounds[k], bounds[k + 1]), name=f"{_WORKER_PREFIX}-{k}", daemon=True
        )
        for k in range(1, n_workers)
    ]
    for thread in threads:
        thread.start()
    span(bounds[0], bounds[1])
    for thread in threads:
        thread.join()
    if errors:
        raise errors[0]
