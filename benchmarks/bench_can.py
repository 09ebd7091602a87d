"""The set-point streamer on python-can's virtual bus: its period, and a stalled bus.

``StreamerPeriod``: 1000 frames at 10 ms while four simulated joints answer
each one. ``StalledBus``: the driver's ``send`` blocks 0.5 s once, 20 frames
into a 200-frame stream; counted are the frames that go out within 5 ms of the
stall's end (a burst of stale set-points; 1 is the frame the driver held) and
the frames skipped.
"""

from __future__ import annotations

import functools
import time
import uuid
from typing import Any

import can
import numpy as np

from cukekin import canbus

FRAMES = 1000
STALL = 0.5  # [s]
STALL_AT = 20
STALL_FRAMES = 200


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


class _StallingBus(can.BusABC):
    """A driver whose send blocks once for STALL seconds; it records when each frame left."""

    def __init__(self) -> None:
        super().__init__(channel="stall")
        self.sent_at: list[float] = []

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        if len(self.sent_at) == STALL_AT:
            time.sleep(STALL)
        self.sent_at.append(time.perf_counter())

    def _recv_internal(self, timeout: float | None) -> tuple[Any, bool]:
        return None, False


@functools.cache
def _stalled() -> tuple[canbus.StreamReport, int]:
    """The report, and the frames sent within 5 ms of the stall's end."""
    bus = _StallingBus()
    try:
        q = np.radians(np.linspace([0, 10, -20, 10], [15, 55, -33, -22], STALL_FRAMES))
        report = canbus.SetpointStreamer(bus, period=0.01).stream(q)
    finally:
        bus.shutdown()
    times = np.array(bus.sent_at)
    resumed = times[STALL_AT]
    burst = int(((times >= resumed) & (times < resumed + 0.005)).sum())
    return report, burst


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

    def track_frames_skipped(self) -> int:
        """Set-points skipped because the host woke more than a period late."""
        return _stream().frames_skipped

    track_frames_skipped.unit = "frames"  # type: ignore[attr-defined]

    def teardown(self) -> None:
        report = _stream()
        if not report.completed or report.sent_index[-1] != FRAMES - 1:
            raise AssertionError("the stream did not reach its last set-point")


class StalledBus:
    """A send that blocks 0.5 s: the plan delayed, never a burst or a skip (measured)."""

    timeout = 60

    def track_burst_frames(self) -> int:
        """Frames out within 5 ms of the stall's end (1: only the frame the driver held)."""
        return _stalled()[1]

    track_burst_frames.unit = "frames"  # type: ignore[attr-defined]

    def track_frames_skipped(self) -> int:
        return _stalled()[0].frames_skipped

    track_frames_skipped.unit = "frames"  # type: ignore[attr-defined]

    def track_delay(self) -> float:
        """How far the stall pushed the rest of the plan back [s] (about the stall)."""
        return _stalled()[0].delay

    track_delay.unit = "s"  # type: ignore[attr-defined]

    def track_frames_sent(self) -> int:
        return _stalled()[0].frames_sent

    track_frames_sent.unit = "frames"  # type: ignore[attr-defined]

    def teardown(self) -> None:
        report, _ = _stalled()
        if report.frames_sent != STALL_FRAMES or not report.completed:
            raise AssertionError("every set-point must be sent, in order, after a stall")
