"""Stream a sampled trajectory as SETPOINT frames on a fixed period."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._errors import BusError, InvalidArgumentError
from .._typing import FloatArray
from .._validate import as_float
from ._protocol import Codec

__all__ = ["SetpointStreamer", "StreamReport"]


def _can() -> Any:
    from ._bus import can_module

    return can_module()


@dataclass(frozen=True, eq=False)
class StreamReport:
    """How a stream went.

    Attributes:
        frames_planned: Set-points to send.
        frames_sent: Set-points sent (each a complete frame of four joints).
        completed: Whether every set-point was sent.
        period: The nominal period [s].
        send_times: When each frame went out, from the first [s], ``(frames_sent,)``.
        stop_reason: None, "stopped" (asked to), "bus error: ...", or a
            monitor's reason (a joint fault or silence).
    """

    frames_planned: int
    frames_sent: int
    completed: bool
    period: float
    send_times: FloatArray = field(repr=False)
    stop_reason: str | None = None

    @property
    def intervals(self) -> FloatArray:
        """Achieved intervals between frames [s]."""
        return np.diff(self.send_times)

    @property
    def mean_period(self) -> float:
        """Mean achieved period [s] (NaN for fewer than two frames)."""
        return float(self.intervals.mean()) if self.frames_sent > 1 else float("nan")

    @property
    def jitter(self) -> float:
        """Standard deviation of the intervals [s]."""
        return float(self.intervals.std()) if self.frames_sent > 1 else float("nan")

    @property
    def deviation(self) -> FloatArray:
        """Each frame's lateness against its absolute deadline [s] (never < 0)."""
        return self.send_times - self.period * np.arange(self.frames_sent)

    @property
    def p99_deviation(self) -> float:
        """99th percentile of the deviation from the deadlines [s]."""
        return float(np.percentile(self.deviation, 99)) if self.frames_sent else float("nan")

    @property
    def max_deviation(self) -> float:
        """Largest deviation from the deadlines [s]."""
        return float(self.deviation.max()) if self.frames_sent else float("nan")


class SetpointStreamer:
    """Sends set-points at absolute deadlines ``t_k = t_0 + k * period``.

    Deadlines are absolute, so a late frame does not delay the next ones (no
    drift accumulates). The wait sleeps until ``spin`` before a deadline, then
    spins. All frames are encoded, and so validated, before the first is sent.
    A set of joints is one frame, so a stop or a bus error never leaves the
    joints with a half-updated set.

    Args:
        bus: A ``can.BusABC`` (``can.Bus(interface="virtual")`` for tests,
            ``socketcan`` on Linux hardware).
        codec: The protocol codec; a new :class:`Codec` by default.
        period: Set-point period [s] (10 ms).
        spin: Busy-wait before each deadline [s].
        clock: Monotonic clock [s] (injectable for tests).
        sleep: Sleep function [s] (injectable for tests).
    """

    def __init__(
        self,
        bus: Any,
        codec: Codec | None = None,
        period: float = 0.01,
        spin: float = 0.0005,
        *,
        clock: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        can = _can()
        if not isinstance(bus, can.BusABC):
            raise InvalidArgumentError("bus", "a can.BusABC", type(bus).__name__)
        self.bus = bus
        self.codec = codec or Codec()
        self.period = as_float(period, "period", positive=True)
        self.spin = as_float(spin, "spin", nonnegative=True)
        self._stop = threading.Event()
        self._clock = clock
        self._sleep = sleep
        self.counter = 0

    def stop(self) -> None:
        """Ask a running :meth:`stream` to stop after the frame in flight."""
        self._stop.set()

    def stream(
        self,
        q: Any,
        *,
        should_stop: Callable[[], str | None] | None = None,
        on_frame: Callable[[int], None] | None = None,
    ) -> StreamReport:
        """Send one SETPOINT frame per row of ``q``, one period apart.

        Args:
            q: Joint set-points [rad], shape ``(N, 4)`` (a trajectory's ``q``).
            should_stop: Called before each frame; a non-None reason stops the
                stream (the monitor uses it for joint faults and silence).
            on_frame: Called after each frame with its index (progress).

        Returns:
            A :class:`StreamReport`.

        Raises:
            FrameEncodeError: a set-point cannot be encoded; nothing was sent.
            BusError: the bus failed; ``exc.report`` tells what was sent.
        """
        can = _can()
        payloads = self.codec.encode_trajectory(q, self.counter)
        self._stop.clear()
        sent_at = np.empty(len(payloads))
        reason: str | None = None
        sent = 0
        clock = self._clock
        start = clock()
        for k, payload in enumerate(payloads):
            if self._stop.is_set():
                reason = "stopped"
                break
            if should_stop is not None:
                reason = should_stop()
                if reason is not None:
                    break
            deadline = start + k * self.period
            remaining = deadline - clock()
            if remaining > self.spin:
                self._sleep(remaining - self.spin)
            while clock() < deadline:
                pass
            message = can.Message(
                arbitration_id=self.codec.setpoint_id, data=payload, is_extended_id=False
            )
            try:
                self.bus.send(message, timeout=self.period)
            except can.CanError as exc:
                report = self._report(len(payloads), sent, sent_at, f"bus error: {exc}")
                raise BusError(str(exc), report) from exc
            sent_at[k] = clock() - start
            sent += 1
            self.counter += 1
            if on_frame is not None:
                on_frame(k)
        return self._report(len(payloads), sent, sent_at, reason)

    def _report(
        self, planned: int, sent: int, sent_at: FloatArray, reason: str | None
    ) -> StreamReport:
        times = sent_at[:sent].copy()
        times.setflags(write=False)
        return StreamReport(planned, sent, sent == planned, self.period, times, reason)
