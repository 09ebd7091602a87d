"""Stream a sampled trajectory as SETPOINT frames on a fixed period, safely."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from .._errors import BusError, CukekinError, InvalidArgumentError, ShapeError
from .._typing import FloatArray
from .._validate import as_float_array, describe, frozen_copy
from ..model import Arm
from ..motion import CAN_PERIOD, Trajectory
from ._bus import as_bus, can_module
from ._check import as_callable, as_wait
from ._errors import SetpointLimitError, SetpointStepError
from ._protocol import Codec
from ._report import StreamReport, period_of
from ._stop import StopKind, StopReason

__all__ = ["DRIVER_ERRORS", "LIMIT_TOLERANCE", "STEP_TOLERANCE", "SetpointStreamer"]

SPIN = 5e-4
"""Default busy-wait before each deadline [s] (at most the period)."""
LIMIT_TOLERANCE = 1e-12
"""How far [rad] a set-point may lie beyond a limit (float noise), far below the 0.01 deg step."""
STEP_TOLERANCE = 1e-6
"""Relative slack of the step checks (float noise of a sampled plan at its limits)."""
DRIVER_ERRORS: tuple[type[BaseException], ...] = (OSError, RuntimeError, ValueError)
"""What a python-can driver raises besides ``can.CanError`` when it fails."""


def _step_limits(value: Any, name: str, default: FloatArray) -> FloatArray:
    """Per-joint step limits: the arm's, or a scalar or 4 values > 0."""
    if value is None:
        array = np.asarray(default, dtype=np.float64)
    else:
        array = as_float_array(value, name)
        if array.shape not in ((), (4,)) or not (array > 0).all():
            raise InvalidArgumentError(name, "a number or 4 numbers > 0, or None", describe(value))
    result: FloatArray = frozen_copy(np.broadcast_to(array, (4,)))
    return result


class SetpointStreamer:
    """Sends set-points at absolute deadlines ``t_k = t_0 + k * period``.

    Deadlines are absolute, so a frame a little late does not delay the next
    ones (no drift accumulates). At most one frame goes out per period: when
    the bus or the host stalls for more than a period, no set-point is
    skipped (skipping ahead along the plan would step faster than the
    velocity limit) and none is sent late in a burst: the stream goes on with
    the next unsent set-point one period after the last frame, the clock of
    the rest of the plan shifts by the stall, and
    :attr:`StreamReport.delay` adds it up. Every set-point is checked against
    the arm's joint limits and the DBC's range before the first is sent, and
    the wire value is rounded to the 0.01 deg step toward the inside of the
    limits, so every frame decodes within them. The steps between set-points
    are checked too: ``|q[k+1] - q[k]| <= vmax * period`` and
    ``|q[k+1] - 2 q[k] + q[k-1]| <= amax * period**2`` (with a relative slack
    of ``STEP_TOLERANCE``); the first row of a stream is not checked against
    the joints' position (the streamer does not know it: start a stream where
    the joints are). The wait sleeps until ``spin``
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
        vmax: Joint velocity limits that bound every step [rad/s], a scalar or
            4 values > 0; the arm's ``velocity_limit`` if None.
        amax: Joint acceleration limits that bound every second difference
            [rad/s^2]; the arm's ``acceleration_limit`` if None.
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
        vmax: Any = None,
        amax: Any = None,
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
        self.vmax = _step_limits(vmax, "vmax", arm.velocity_limit)
        self.amax = _step_limits(amax, "amax", arm.acceleration_limit)
        self._clock: Callable[[], float] = as_callable(clock, "clock")
        self._sleep: Callable[[float], None] | None = as_callable(sleep, "sleep", optional=True)
        self._stop = threading.Event()
        self.counter = 0
        scale = self.codec.angle_scale
        # clipped to the DBC's counts first: a URDF's +-1e300 must not overflow int64
        low = round(self.codec.angle_min / scale)
        high = round(self.codec.angle_max / scale)
        lowest = np.ceil(np.degrees(arm.lower) / scale - 1e-9)
        highest = np.floor(np.degrees(arm.upper) / scale + 1e-9)
        self._lowest = np.clip(lowest, low, high).astype(np.int64)
        self._highest = np.clip(highest, low, high).astype(np.int64)

    def stop(self) -> None:
        """End a running :meth:`stream` before its next frame (within one period).

        The request latches until a stream acts on it: a stop asked before
        :meth:`stream` is entered ends that stream before its first frame
        (nothing is sent). The report's ``stop_reason`` is
        ``StopKind.STOPPED``, and the request is then cleared.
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
        angles = self._angles(q)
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

    def _angles(self, q: Any) -> FloatArray:
        """``q`` as ``(N, 4)`` floats [rad] (a Trajectory's, checked for its period)."""
        if isinstance(q, Trajectory):
            q = self._on_period(q)
        angles = as_float_array(q, "q", last=4, finite=False)
        if angles.ndim != 2:
            raise ShapeError("q", "shape (N, 4)", f"shape {angles.shape}")
        return angles

    def check_steps(self, q: Any, before: Any = None, *, argument: str = "q") -> None:
        """Refuse set-points that step faster than ``vmax`` or ``amax`` allow.

        Args:
            q: Joint set-points [rad], shape ``(N, 4)``.
            before: The set-points just before ``q`` [rad], ``(M, 4)`` (the
                last ones sent, for a replan), or None.
            argument: The argument the error names.

        Raises:
            SetpointStepError: a step ``|q[k+1] - q[k]|`` above ``vmax *
                period`` or a second difference above ``amax * period**2``.
        """
        angles = np.asarray(q, dtype=np.float64).reshape(-1, 4)
        head = np.empty((0, 4)) if before is None else np.asarray(before, np.float64)
        rows = np.concatenate([head.reshape(-1, 4), angles])
        offset = len(rows) - len(angles)  # row i of rows is row i - offset of q
        slack = 1.0 + STEP_TOLERANCE
        h = self.period
        for order, limit, what in (
            (1, self.vmax * h, "velocity"),
            (2, self.amax * h * h, "acceleration"),
        ):
            if len(rows) <= order:
                continue
            steps = np.abs(np.diff(rows, n=order, axis=0))
            bad = ~(steps <= limit * slack + 1e-15)  # NaN counts as bad
            bad[: max(0, offset - order)] = False  # steps wholly inside ``before``
            if bad.any():
                first, joint = (int(i) for i in np.argwhere(bad)[0])
                rate = float(steps[first, joint]) / h**order
                bound = float(limit[joint]) / h**order
                raise SetpointStepError(
                    argument,
                    self.arm.joint_names[joint],
                    first + order - offset,
                    what,
                    rate,
                    bound,
                )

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
                deadline; None keeps the plan, set-points ``(M, 4)``, ``M >=
                1``, replace rows ``k`` onwards (their first row is the plan's
                state at row ``k``, e.g. a :func:`cukekin.retarget` from it, so
                the switch has no jump). They are checked like ``q``, and the
                step from the rows before ``k`` into them too; refused
                set-points raise, the stream stops before row ``k`` (the
                joints hold the last frame sent) and the error's ``report``
                (and message) tell what was sent.

        Returns:
            A :class:`StreamReport`.

        Raises:
            InvalidArgumentError: a Trajectory sampled on another period; nothing was sent.
            SetpointLimitError: a set-point is outside the joint limits; nothing was sent.
            SetpointStepError: set-points step faster than ``vmax`` or
                ``amax`` allow; nothing was sent.
            FrameEncodeError: a set-point cannot be encoded; nothing was sent.
            BusError: the bus failed; ``exc.report`` tells what was sent.
        """
        should_stop = as_callable(should_stop, "should_stop", optional=True)
        on_frame = as_callable(on_frame, "on_frame", optional=True)
        replan = as_callable(replan, "replan", optional=True)
        angles = self._angles(q)
        counts = self.setpoint_counts(angles)
        self.check_steps(angles)
        can = can_module()
        planned = len(counts)
        sent_at = np.empty(planned)
        sent_index = np.empty(planned, dtype=np.int64)
        sent = skipped = 0
        delay = 0.0
        reason: StopReason | None = None
        clock, period = self._clock, self.period
        k = 0
        message = self._message(can, counts[0]) if planned else None
        start = clock()
        while k < planned:
            if replan is not None:
                update = replan(k)
                if update is not None:
                    try:
                        rows = self._angles(update)
                        if not len(rows):
                            raise InvalidArgumentError(
                                "replan", "None or set-points (M, 4) with M >= 1", "shape (0, 4)"
                            )
                        new_counts = self.setpoint_counts(rows)
                        self.check_steps(rows, angles[max(0, k - 2) : k], argument="replan")
                    except CukekinError as exc:
                        report = self._report(
                            planned, sent, skipped, sent_at, sent_index, None, delay
                        )
                        _refused(exc, k, report)
                        raise
                    counts = np.concatenate([counts[:k], new_counts])
                    angles = np.concatenate([angles[:k], rows])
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
                self._stop.clear()  # consumed: this stream acts on it
                reason = StopReason(StopKind.STOPPED)
            if reason is not None:
                break
            late = clock() - (start + k * period)
            if late > period:  # woke in a later slot: delay the rest, never skip ahead
                start += late
                delay += late
            began = clock()
            try:
                self.bus.send(message, timeout=period)
            except (can.CanError, *DRIVER_ERRORS) as exc:
                failure = StopReason(StopKind.BUS_ERROR, detail=f"{type(exc).__name__}: {exc}")
                report = self._report(planned, sent, skipped, sent_at, sent_index, failure, delay)
                raise BusError(str(exc) or type(exc).__name__, report) from exc
            finished = clock()
            sent_at[sent] = finished - start + delay
            sent_index[sent] = k
            sent += 1
            self.counter += 1
            if on_frame is not None:
                on_frame(k)
            if finished - began > period:
                # a stalled driver held this frame past its slot: the next frame goes
                # one period after it returned, never right behind it
                held = finished - (start + k * period)
                start += held
                delay += held
            k += 1
        return self._report(planned, sent, skipped, sent_at, sent_index, reason, delay)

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
        delay: float = 0.0,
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
            delay,
        )


def _refused(error: CukekinError, row: int, report: StreamReport) -> None:
    """Say in ``error`` that a replan at ``row`` was refused after ``report``'s frames."""
    text = str(error).replace("; nothing was sent", "")
    sent = report.frames_sent
    error.args = (
        f"{text}; replan at row {row} refused: the stream stopped before row {row} "
        f"after {sent} frame{'' if sent == 1 else 's'} were sent (see .report)",
    )
    error.report = report  # type: ignore[attr-defined]
