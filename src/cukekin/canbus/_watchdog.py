"""The monitor's check before each set-point: a stop, a duplicate, a fault or silence."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from ._collector import Collector
from ._protocol import JOINTS
from ._stop import StopKind, StopReason

__all__ = ["health_check"]


def health_check(
    collector: Collector, watchdog: float, stop: threading.Event
) -> Callable[[], StopReason | None]:
    """A ``should_stop`` for the streamer, from now on.

    Args:
        collector: The monitor's receive thread.
        watchdog: A joint silent this long stops the stream [s]; the clock
            starts now, so the joints have ``watchdog`` to answer the first
            set-points.
        stop: The monitor's stop request.

    Returns:
        A callable: the first reason to stop, or None.
    """
    started = time.perf_counter()

    def check() -> StopReason | None:
        if stop.is_set():
            return StopReason(StopKind.STOPPED)
        if collector.duplicates:
            names = tuple(JOINTS[k] for k in sorted(collector.duplicates))
            return StopReason(StopKind.DUPLICATE, names)
        for k, status in enumerate(collector.latest):
            if status is not None and status.fault:
                return StopReason(StopKind.FAULT, (JOINTS[k],), status.fault_code)
        now = time.perf_counter()
        if now - started > watchdog:
            silent = tuple(
                JOINTS[k] for k, t in enumerate(collector.received_at) if now - t > watchdog
            )
            if silent:
                return StopReason(StopKind.SILENT, silent)
        return None

    return check
