"""The set-point streamer's period on python-can's virtual bus (1000 frames at 10 ms)."""

from __future__ import annotations

import functools
import uuid

import numpy as np

from cukekin import canbus

FRAMES = 1000


@functools.cache
def _stream() -> canbus.StreamReport:
    """Stream 1000 set-points while four simulated joints answer each one."""
    channel = f"bench-{uuid.uuid4().hex}"
    nodes = canbus.start_simulated_joints(channel=channel)
    bus = canbus.open_bus("virtual", channel)
    try:
        q = np.radians(np.linspace([0, 10, -20, 10], [15, 55, -33, -22], FRAMES))
        return canbus.SetpointStreamer(bus, period=0.01).stream(q)
    finally:
        bus.shutdown()
        for node in nodes:
            node.stop()


class StreamerPeriod:
    """Achieved period and jitter against absolute 10 ms deadlines (measured, not asserted)."""

    timeout = 120

    def track_mean_period_ms(self) -> float:
        return _stream().mean_period * 1e3

    track_mean_period_ms.unit = "ms"  # type: ignore[attr-defined]

    def track_jitter_std_ms(self) -> float:
        return _stream().jitter * 1e3

    track_jitter_std_ms.unit = "ms"  # type: ignore[attr-defined]

    def track_p99_deviation_ms(self) -> float:
        return _stream().p99_deviation * 1e3

    track_p99_deviation_ms.unit = "ms"  # type: ignore[attr-defined]

    def track_max_deviation_ms(self) -> float:
        return _stream().max_deviation * 1e3

    track_max_deviation_ms.unit = "ms"  # type: ignore[attr-defined]

    def track_total_drift_ms(self) -> float:
        """Lateness of the last frame: stays below one period with absolute deadlines."""
        return float(_stream().deviation[-1]) * 1e3

    track_total_drift_ms.unit = "ms"  # type: ignore[attr-defined]

    def teardown(self) -> None:
        if not _stream().completed:
            raise AssertionError("the stream did not complete")
