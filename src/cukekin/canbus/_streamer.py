"""Stream a sampled trajectory as SETPOINT frames on a fixed period, safely."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from .._errors import BusError, InvalidArgumentError, ShapeError
from .._typing import FloatArray
from .._validate import as_float_array, describe
from ..model import Arm
from ..motion import CAN_PERIOD, Trajectory
from ._bus import as_bus, can_module
from ._check import as_callable, as_wait
from ._errors import SetpointLimitError
from ._protocol import Codec
from ._report import StreamReport, period_of
from ._stop import StopKind, StopReason

__all__ = ["DRIVER_ERRORS", "LIMIT_TOLERANCE", "SetpointStreamer"]

SPIN = 5e-4
"""Default busy-wait before each deadline [s] (at most the period)."""
LIMIT_TOLERANCE = 1e-12
"""How far [rad] a set-point may lie beyond a limit (float noise), far below the 0.01 deg step."""
DRIVER_ERRORS: tuple[type[BaseException], ...] = (OSError, RuntimeError, ValueError)
"""What a python-can driver raises besides ``can.CanError`` when it fails."""


class SetpointStreamer:
    """Sends set-points at absolute deadlines ``t_k = t_0 + k * period``.

    Deadlines are absolute, so a late frame does not delay the next ones (no
    drift accumulates). Each set-point owns the slot from its deadline to the
    next, and at most one frame goes out per slot: when the bus or the host
    stalls for more than a period, the set-points whose slots passed are
    skipped, never sent late in a burst, and the stream resumes on the plan's
    clock with the set-point of the next slot;
    :attr:`StreamReport.frames_skipped` counts them, and the last set-point
    (the goal) is always sent. Every set-point is checked against
    the arm's joint limits and the DBC's range before the first is sent, and
    the wire value is rounded to the 0.01 deg step toward the inside of the
    limits, so every frame decodes within them. The wait sleeps until ``spin``
    before a deadline, then spins. A set of joints is one frame, so a stop or
    a bus error never leaves the joints with a half-updated set.

    Args:
        bus: A ``can.BusABC`` (``can.Bus(interface="virtual")`` for tests,
            ``socketcan`` on Linux hardware).
        codec: The protocol codec; a new :class:`Codec` by default.
        period: Set-point period [s], 0.1 ms to 1 s (the controller clock's 10 ms).
        spin: Busy-wait before each deadline [s], at most ``period``; 0.5 ms
            (or the period, if shorter) if None.
        arm: The arm whose joint limits bound every set-point (4 joints); the
            paper's :class:`~cukekin.CucumberArm` by default.
        clock: Monotonic clock [s] (injectable for tests).
        sleep: Sleep function [s] (injectable for tests); by default the
            wait wakes at once on :meth:`stop`.
    """

    def __init__(
        self,
        bus: Any,
        codec: Codec | None = None,
        period: float = CAN_PERIOD,
        spin: float | None = None,
        *,
        arm: Arm | None = None,
        clock: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] | None = None,
    ) -> None:
        self.bus = as_bus(bus)
        if codec is not None and not isinstance(codec, Codec):
            raise InvalidArgumentError("codec", "a canbus.Codec or None", describe(codec))
        self.period = period_of(period)
        self.spin = (
            min(SPIN, self.period)
            if spin is None
            else as_wait(spin, "spin", positive=False, high=self.period)
        )
        if arm is None:
            from ..cucumber import CucumberArm

            arm = CucumberArm()
        if not isinstance(arm, Arm) or arm.n != 4:
            raise InvalidArgumentError("arm", "an Arm with 4 joints, or None", describe(arm))
        self.codec = Codec() if codec is None else codec
        self.arm = arm
        self._clock: Callable[[], float] = as_callable(clock, "clock")
        self._sleep: Callable[[float], None] | None = as_callable(sleep, "sleep", optional=True)
        self._stop = threading.Event()
        self.counter = 0
        scale = self.codec.angle_scale
        self._lowest = np.ceil(np.degrees(arm.lower) / scale - 1e-9).astype(np.int64)
        self._highest = np.floor(np.degrees(arm.upper) / scale + 1e-9).astype(np.int64)

    def stop(self) -> None:
        """End a running :meth:`stream` before its next frame (within one period).

        A stop asked at any moment after :meth:`stream` was entered ends it;
        the report's ``stop_reason`` is ``StopKind.STOPPED``.
        """
        self._stop.set()

    def setpoint_counts(self, q: Any) -> np.ndarray:
        """The wire counts of a stream, checked against the limits; nothing is sent.

        Args:
            q: Joint set-points [rad], shape ``(N, 4)``, or a :class:`~cukekin.Trajectory`
                sampled on the streamer's period (its ``q``).

        Returns:
            int64 counts, ``(N, 4)``, each within the joint's limits.

        Raises:
            ShapeError: ``q`` is not ``(N, 4)``.
            InvalidArgumentError: a Trajectory sampled on another period.
            SetpointLimitError: a set-point is outside its joint's limits.
            FrameEncodeError: a set-point is not finite or out of the DBC's range.
        """
        if isinstance(q, Trajectory):
            q = self._on_period(q)
        angles = as_float_array(q, "q", last=4, finite=False)
        if angles.ndim != 2:
            raise ShapeError("q", "shape (N, 4)", f"shape {angles.shape}")
        lower, upper = self.arm.lower, self.arm.upper
        counts = self.codec.setpoint_counts(angles)  # NaN, inf, out of the DBC's range
        outside = (angles < lower - LIMIT_TOLERANCE) | (angles > upper + LIMIT_TOLERANCE)
        if outside.any():
            sample, joint = (int(i) for i in np.argwhere(outside)[0])
            raise SetpointLimitError(
                self.arm.joint_names[joint],
                float(angles[sample, joint]),
                float(lower[joint]),
                float(upper[joint]),
                sample,
            )
        result: np.ndarray = np.clip(counts, self._lowest, self._highest)
        return result

    def _on_period(self, trajectory: Trajectory) -> FloatArray:
        """The set-points of ``trajectory`` if it is sampled every :attr:`period`."""
        steps = np.diff(trajectory.t)
        if steps.size and not np.allclose(steps, self.period, rtol=1e-6, atol=0.0):
            raise InvalidArgumentError(
                "q",
                f"a Trajectory sampled every {self.period:g} s, the streamer's period (sample "
                "the move with period=streamer.period)",
                f"one sampled every {float(np.median(steps)):g} s (median)",
            )
        return trajectory.q

    def stream(
        self,
        q: Any,
        *,
        should_stop: Callable[[], StopReason | None] | None = None,
        on_frame: Callable[[int], None] | None = None,
        replan: Callable[[int], Any] | None = None,
    ) -> StreamReport:
        """Send one SETPOINT frame per row of ``q``, one period apart.

        Args:
            q: Joint set-points [rad], shape ``(N, 4)``, or a
                :class:`~cukekin.Trajectory` sampled every ``period`` (its ``q`` is sent).
            should_stop: Called before each frame; a :class:`StopReason` stops
                the stream (the monitor uses it for joint faults and silence).
            on_frame: Called after each frame with its plan row (progress).
            replan: Called with the row ``k`` about to be sent, before its
                deadline; None keeps the plan, set-points ``(M, 4)`` replace
                rows ``k`` onwards (their first row is the plan's state at
                row ``k``, e.g. a :func:`cukekin.retarget` from it, so the
                switch has no jump). They are checked like ``q``; a
                set-point outside the limits raises and the joints hold the
                last frame sent.

        Returns:
            A :class:`StreamReport`.

        Raises:
            InvalidArgumentError: a Trajectory sampled on another period; nothing was sent.
            SetpointLimitError: a set-point is outside the joint limits; nothing was sent.
            FrameEncodeError: a set-point cannot be encoded; nothing was sent.
            BusError: the bus failed; ``exc.report`` tells what was sent.
        """
        self._stop.clear()  # first: any stop from here on ends this stream
        should_stop = as_callable(should_stop, "should_stop", optional=True)
        on_frame = as_callable(on_frame, "on_frame", optional=True)
        replan = as_callable(replan, "replan", optional=True)
        counts = self.setpoint_counts(q)
        can = can_module()
        planned = len(counts)
        sent_at = np.empty(planned)
        sent_index = np.empty(planned, dtype=np.int64)
        sent = skipped = 0
        reason: StopReason | None = None
        clock, period = self._clock, self.period
        k = 0
        message = self._message(can, counts[0]) if planned else None
        start = clock()
        while k < planned:
            if replan is not None:
                update = replan(k)
                if update is not None:
                    counts = np.concatenate([counts[:k], self.setpoint_counts(update)])
                    planned = len(counts)
                    sent_at = np.concatenate([sent_at, np.empty(planned)])[:planned]
                    sent_index = np.concatenate([sent_index, np.empty(planned, np.int64)])
                    sent_index = sent_index[:planned]
                    message = None
            if k or message is None:
                message = self._message(can, counts[k])
            self._wait(start + k * period)
            if should_stop is not None:
                reason = should_stop()
                if reason is not None and not isinstance(reason, StopReason):
                    raise InvalidArgumentError(
                        "should_stop",
                        "a callable returning a StopReason or None",
                        describe(reason),
                    )
            if reason is None and self._stop.is_set():
                reason = StopReason(StopKind.STOPPED)
            if reason is not None:
                break
            due = min(int((clock() - start) / period), planned - 1)
            if due > k:  # woke in a later slot: send that slot's set-point, skip the missed
                skipped += due - k
                k = due
                message = self._message(can, counts[k])
            began = clock()
            try:
                self.bus.send(message, timeout=period)
            except (can.CanError, *DRIVER_ERRORS) as exc:
                failure = StopReason(StopKind.BUS_ERROR, detail=f"{type(exc).__name__}: {exc}")
                report = self._report(planned, sent, skipped, sent_at, sent_index, failure)
                raise BusError(str(exc) or type(exc).__name__, report) from exc
            finished = clock()
            done = finished - start
            sent_at[sent] = done
            sent_index[sent] = k
            sent += 1
            self.counter += 1
            if on_frame is not None:
                on_frame(k)
            following = k + 1
            if finished - began > period and following < planned:
                # a stalled driver held this frame past its slot: the next frame is the
                # first whose slot is still ahead, never one right behind it
                following = min(max(following, int(done / period) + 1), planned - 1)
                skipped += following - (k + 1)
            k = following
        return self._report(planned, sent, skipped, sent_at, sent_index, reason)

    def _message(self, can: Any, counts: np.ndarray) -> Any:
        payload = self.codec.pack_setpoint(counts, self.counter)
        return can.Message(
            arbitration_id=self.codec.setpoint_id, data=payload, is_extended_id=False
        )

    def _wait(self, deadline: float) -> None:
        """Sleep until ``spin`` before ``deadline``, then spin; a stop ends the wait."""
        clock = self._clock
        while not self._stop.is_set():
            remaining = deadline - clock()
            if remaining <= self.spin:
                break
            if self._sleep is None:
                self._stop.wait(remaining - self.spin)
            else:
                self._sleep(remaining - self.spin)
        while clock() < deadline and not self._stop.is_set():
            pass

    def _report(
        self,
        planned: int,
        sent: int,
        skipped: int,
        sent_at: FloatArray,
        sent_index: np.ndarray,
        reason: StopReason | None,
    ) -> StreamReport:
        completed = reason is None and sent + skipped == planned
        return StreamReport(
            planned,
            sent,
            completed,
            self.period,
            sent_at[:sent],
            reason,
            skipped,
            sent_index[:sent],
        )
