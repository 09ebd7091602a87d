"""Timing helpers shared by the track_* benchmarks (median of repeats)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_seconds(fn: Callable[[], object], repeat: int = 7, min_time: float = 0.05) -> float:
    """Median wall time of one call of ``fn`` [s], over ``repeat`` timed batches.

    Each batch runs ``fn`` often enough to last ``min_time``, so short calls are
    not lost in the clock's resolution.
    """
    fn()  # warm caches, thread pools and allocators
    start = time.perf_counter()
    fn()
    once = max(time.perf_counter() - start, 1e-9)
    number = max(1, int(min_time / once))
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - start) / number)
    return statistics.median(samples)
