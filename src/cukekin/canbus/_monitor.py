"""The upper monitor: the paper's control flow over CAN.

Initialise; wait until all four joints have reported their start angles;
take a target; inverse kinematics; plan a cycloidal move; stream it; collect
the angles the joints report at the end. Then the next target, from there.
The receive thread lives in ``_collector``, the check before each set-point in
``_watchdog``, the CSV targets in ``_targets``.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._errors import (
    BusError,
    InvalidArgumentError,
    JointFault,
    JointLimitError,
    JointsSilent,
    UnreachableTarget,
)
from .._typing import FloatArray
from .._validate import as_float_array, describe, frozen, frozen_copy
from ..cucumber import CucumberArm
from ..model import Arm
from ..motion import CAN_PERIOD, Trajectory, min_duration, retarget, sampled_cycloidal
from ._bus import as_bus, can_module
from ._check import as_callable, as_real, as_wait
from ._collector import Collector
from ._errors import DuplicateNode
from ._protocol import JOINTS, Codec
from ._report import StreamReport
from ._stats import BusStats
from ._stop import StopKind
from ._streamer import DRIVER_ERRORS, LIMIT_TOLERANCE, SetpointStreamer
from ._watchdog import health_check

__all__ = ["START_TOLERANCE", "CycleResult", "UpperMonitor"]

START_TOLERANCE = math.radians(0.5)
"""How far [rad] a reported start angle may lie beyond a limit (encoder noise and the
servo's dead band, at most about 0.5 deg): it is clamped onto the limit."""


def _vector(value: Any, name: str, shape: tuple[int, ...]) -> FloatArray:
    array = as_float_array(value, name, last=shape[-1])
    if array.shape != shape:
        raise InvalidArgumentError(name, f"shape {shape}", f"shape {array.shape}")
    result: FloatArray = frozen_copy(array)
    return result


@dataclass(frozen=True, eq=False)
class CycleResult:
    """One target through the whole cycle.

    Attributes:
        target: Tool target in the base frame [m], ``(3,)``.
        q_start: Where the move started [rad], ``(4,)``: the previous move's
            last set-point when that move completed (in :meth:`UpperMonitor.run`),
            else the joint angles reported before the move (clamped onto a
            limit within ``START_TOLERANCE``).
        q_command: The IK solution, the move's last set-point [rad], ``(4,)``.
        q_reached: Joint angles reported after the move [rad], ``(4,)``.
        trajectory: The streamed plan.
        stream: How the streaming went (``stream.stop_reason`` is
            ``StopKind.STOPPED`` if :meth:`UpperMonitor.stop` ended it).
        reported: The joints' latest reported angles as each set-point went
            out [rad], ``(frames_sent, 4)``: the servo's tracking, for plots.
        reason: Why the target was not moved to (an unreachable target in
            :meth:`UpperMonitor.run`: the :class:`~cukekin.UnreachableTarget`'s
            message), or None for a move. Without a move the joints held
            still: ``q_command`` and ``q_reached`` are ``q_start``, the
            trajectory is that one sample and the stream sent nothing.
    """

    target: FloatArray
    q_start: FloatArray
    q_command: FloatArray
    q_reached: FloatArray
    trajectory: Trajectory = field(repr=False)
    stream: StreamReport = field(repr=False)
    reported: FloatArray = field(repr=False)
    reason: str | None = None

    def __post_init__(self) -> None:
        if self.reason is not None and not isinstance(self.reason, str):
            raise InvalidArgumentError("reason", "a str or None", describe(self.reason))
        if not isinstance(self.trajectory, Trajectory):
            raise InvalidArgumentError("trajectory", "a Trajectory", describe(self.trajectory))
        if not isinstance(self.stream, StreamReport):
            raise InvalidArgumentError("stream", "a StreamReport", describe(self.stream))
        values = {
            "target": _vector(self.target, "target", (3,)),
            "q_start": _vector(self.q_start, "q_start", (4,)),
            "q_command": _vector(self.q_command, "q_command", (4,)),
            "q_reached": _vector(self.q_reached, "q_reached", (4,)),
        }
        reported = as_float_array(self.reported, "reported", last=4, finite=False)
        if reported.shape != (self.stream.frames_sent, 4):
            raise InvalidArgumentError(
                "reported", f"shape ({self.stream.frames_sent}, 4)", f"shape {reported.shape}"
            )
        values["reported"] = frozen_copy(reported)
        for name, value in values.items():
            object.__setattr__(self, name, value)

    @property
    def moved(self) -> bool:
        """Whether the target was moved to (False for an unreachable one: see :attr:`reason`)."""
        return self.reason is None

    @classmethod
    def unreachable(
        cls, target: Any, q: Any, error: UnreachableTarget, period: float = CAN_PERIOD
    ) -> CycleResult:
        """The result of a target that was not moved to: the joints hold ``q``.

        Args:
            target: The tool target [m], 3 values.
            q: Where the joints are, and stay [rad], 4 values.
            error: Why the target is unreachable.
            period: The set-point period [s] of the stream that was not sent.
        """
        hold = _vector(q, "q", (4,))
        still = np.zeros((1, 4))
        trajectory = Trajectory(np.zeros(1), hold[None, :], still, still)
        stream = StreamReport(0, 0, False, period, np.empty(0))
        return cls(target, hold, hold, hold, trajectory, stream, np.empty((0, 4)), str(error))

    @property
    def joint_error(self) -> FloatArray:
        """Reached minus commanded [rad], ``(4,)``."""
        result: FloatArray = self.q_reached - self.q_command
        return result


JERK_TIME = 0.1
"""Default jerk limit of a retarget: the acceleration limit reached from 0 in this long [s]."""


def _joined(plans: list[Trajectory], rows: list[int], period: float) -> Trajectory:
    """The streamed plan: each plan's rows up to the row its successor replaced."""
    ends = [*rows[1:], rows[-1] + plans[-1].n_samples]
    parts = [(p, end - start) for p, start, end in zip(plans, rows, ends, strict=True)]
    q, dq, ddq = (np.concatenate([getattr(p, a)[:n] for p, n in parts]) for a in ("q", "dq", "ddq"))
    t = np.arange(q.shape[0], dtype=np.float64) * period
    return Trajectory(t, q, dq, ddq, waypoint_times=np.array([0.0, t[-1]]))


def _limits(value: Any, name: str, default: FloatArray) -> FloatArray:
    """Per-joint planning limits: the arm's, or a scalar or 4 values > 0."""
    if value is None:
        return default
    array = as_float_array(value, name)
    if array.shape not in ((), (4,)):
        raise InvalidArgumentError(name, "a number or 4 numbers > 0", f"shape {array.shape}")
    if not (array > 0).all():
        raise InvalidArgumentError(name, "numbers > 0", repr(array.tolist()))
    result: FloatArray = frozen_copy(np.broadcast_to(array, (4,)))
    return result


class UpperMonitor:
    """The planning computer of the paper, on a CAN bus.

    Every set-point it sends lies within the arm's joint limits (the streamer
    refuses any other); a start angle outside them is refused before planning
    (:class:`~cukekin.JointLimitError`), never driven from.

    Args:
        bus: A ``can.BusABC`` shared by the streamer and the status reader.
        arm: The arm model (IK, limits); the paper's by default.
        period: Set-point period [s].
        vmax: Joint velocity limits for planning [rad/s], a scalar or 4
            values; the arm's ``velocity_limit`` if None.
        amax: Joint acceleration limits [rad/s^2]; the arm's
            ``acceleration_limit`` if None.
        pitch: Wrist constraint theta2 + theta3 + theta4 [rad].
        report_timeout: How long to wait for the joints' reports [s].
        settle: Wait after the last set-point before collecting angles [s].
        watchdog: A joint silent this long while streaming stops it [s].
        jmax: Joint jerk limits for a retarget [rad/s^3], a scalar or 4
            values; ``JERK_TIME``-fold the acceleration's rate
            (``amax / JERK_TIME``) if None.
    """

    def __init__(
        self,
        bus: Any,
        arm: Arm | None = None,
        *,
        period: float = CAN_PERIOD,
        vmax: Any = None,
        amax: Any = None,
        pitch: float = 0.0,
        report_timeout: float = 1.0,
        settle: float = 0.3,
        watchdog: float = 0.1,
        jmax: Any = None,
    ) -> None:
        as_bus(bus)
        if arm is None:
            arm = CucumberArm()
        if not isinstance(arm, Arm) or arm.n != 4:
            raise InvalidArgumentError(
                "arm",
                "an Arm of 4 joints (the bus has 4 joint controllers), or None",
                describe(arm),
            )
        self.arm = arm
        self.vmax = _limits(vmax, "vmax", arm.velocity_limit)
        self.amax = _limits(amax, "amax", arm.acceleration_limit)
        self.jmax = _limits(jmax, "jmax", frozen(self.amax / JERK_TIME))
        self.pitch = as_real(pitch, "pitch", finite=True)
        self.report_timeout = as_wait(report_timeout, "report_timeout")
        self.settle = as_wait(settle, "settle", positive=False)
        self.watchdog = as_wait(watchdog, "watchdog")
        self.codec = Codec()
        self.streamer = SetpointStreamer(
            bus, self.codec, period, arm=arm, vmax=self.vmax, amax=self.amax
        )
        self.bus = bus
        self.period = self.streamer.period
        self._stop = threading.Event()
        self._collector = Collector(bus, self.codec)
        self._request = 0
        self._lock = threading.Lock()
        self._pending: FloatArray | None = None

    @property
    def stats(self) -> BusStats:
        """Frames received that could not be used, counter gaps, duplicates (a snapshot)."""
        return self._collector.stats

    def stop(self) -> None:
        """End the move in progress within one period, and :meth:`run` before its next move.

        The move's result says ``StopKind.STOPPED``; the joints hold the last
        set-point sent. The request latches until a move or :meth:`run` acts
        on it: a stop asked just before :meth:`move` or :meth:`run` is entered
        ends it before its first frame, and is then cleared.
        """
        self._stop.set()
        self.streamer.stop()

    def close(self) -> None:
        """Stop the status reader (the bus stays open: it is the caller's)."""
        self._collector.close()

    def __enter__(self) -> UpperMonitor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def retarget(self, target: Any) -> None:
        """Move to ``target`` instead, from wherever the move in progress is.

        Safe to call from another thread (the vision system's). Before the
        next set-point the monitor solves the IK of ``target`` near the
        plan's state there and switches to :func:`cukekin.retarget` from
        that state (position, velocity and acceleration): no jump in any of
        them. The result's ``target``, ``q_command`` and ``trajectory`` are
        the new ones. Without a move in progress the call has no effect on
        the next one.

        The switch waits for a set-point whose state the limits can be kept
        from (``|dq + ddq |ddq| / (2 jmax)| <= vmax``: not while a joint still
        accelerates hard towards its velocity limit), a period or a few later.

        Args:
            target: Tool target in the base frame [m], 3 values.

        Raises:
            UnreachableTarget: the IK has no solution in the limits (checked
                here, in the caller's thread; the move goes on unchanged).
        """
        point = _vector(target, "target", (3,))
        self.arm.ik(point, pitch=self.pitch, strict=True)
        with self._lock:
            self._pending = point

    def report_angles(self, timeout: float | None = None) -> FloatArray:
        """Ask every joint for its angle and wait for all four.

        Args:
            timeout: How long to wait [s], at most an hour; ``report_timeout``
                if None.

        Returns:
            The reported angles [rad], ``(4,)``.

        Raises:
            JointsSilent: naming the joints that did not answer in time.
            JointFault: a joint reports a fault.
            DuplicateNode: two nodes answer as the same joint.
            BusError: the request could not be sent.
        """
        can = can_module()
        wait = self.report_timeout if timeout is None else as_wait(timeout, "timeout")
        since = time.perf_counter()
        message = can.Message(
            arbitration_id=self.codec.request_id,
            data=self.codec.encode_request(self._request),
            is_extended_id=False,
        )
        self._request += 1
        try:
            self.bus.send(message, timeout=wait)
        except (can.CanError, *DRIVER_ERRORS) as exc:
            raise BusError(f"{type(exc).__name__}: {exc}") from exc
        statuses = self._collector.wait_all_after(since, wait)
        for status in statuses:
            if status.fault:
                raise JointFault(JOINTS[status.joint], status.fault_code)
        return np.array([s.angle for s in statuses])

    def check_start(self, q_start: Any) -> FloatArray:
        """``q_start`` [rad], ``(4,)``, if the arm may be driven from there.

        A joint resting on a limit reports a little beyond it (encoder noise,
        the servo's dead band): a reading within ``START_TOLERANCE`` (0.5 deg)
        of a limit is clamped onto it.

        Args:
            q_start: Joint angles [rad], 4 values.

        Raises:
            JointLimitError: a joint is more than ``START_TOLERANCE`` outside
                its limits (move it inside by hand or with the drive's own
                jog, then report again).
        """
        q = np.array(_vector(q_start, "q_start", (4,)))
        lower, upper = self.arm.lower, self.arm.upper
        slack = START_TOLERANCE + LIMIT_TOLERANCE
        for k in range(4):
            if not lower[k] - slack <= q[k] <= upper[k] + slack:
                raise JointLimitError(
                    self.arm.joint_names[k], float(q[k]), float(lower[k]), float(upper[k])
                )
        result: FloatArray = frozen(np.clip(q, lower, upper))
        return result

    def move(
        self,
        target: Any,
        q_start: Any,
        on_frame: Callable[[int, int], None] | None = None,
    ) -> CycleResult:
        """IK, plan and stream one target from ``q_start``; collect the angles reached.

        Args:
            target: Tool target in the base frame [m], 3 values.
            q_start: Where the joints are [rad], 4 values (a report).
            on_frame: Progress callback ``(frame, frames)`` while streaming.

        Returns:
            A :class:`CycleResult`; ``stream.stop_reason`` says if :meth:`stop`
            ended it early.

        Raises:
            JointLimitError: ``q_start`` is outside the joint limits (refused
                before planning; nothing was sent).
            UnreachableTarget: the IK has no solution in the limits.
            JointFault, JointsSilent: a joint failed mid-stream (streaming stopped).
            DuplicateNode: two nodes answer as one joint (streaming stopped).
            BusError: the bus failed (streaming stopped).
        """
        with self._lock:
            self._pending = None
        return self._move(target, q_start, on_frame)

    def _move(
        self, target: Any, q_start: Any, on_frame: Callable[[int, int], None] | None
    ) -> CycleResult:
        point = _vector(target, "target", (3,))
        start = self.check_start(q_start)
        progress = as_callable(on_frame, "on_frame", optional=True)
        self._collector.check_duplicates()
        solution = self.arm.ik(point, pitch=self.pitch, q_near=start, strict=True)
        q_goal = np.array(solution.q)
        duration = float(min_duration(start, q_goal, self.vmax, self.amax))
        plan = sampled_cycloidal(start, q_goal, max(duration, self.period), self.period)
        frames = plan.n_samples
        reported: list[list[float]] = []
        latest = self._collector.latest

        def record(k: int) -> None:
            reported.append([np.nan if s is None else s.angle for s in latest])
            if progress is not None:
                progress(k, frames)

        check = health_check(self._collector, self.watchdog, self._stop)
        streamed = [plan]  # the plan, then each retarget from the row it replaced
        rows = [0]

        def replan(k: int) -> FloatArray | None:
            nonlocal point, q_goal, frames
            with self._lock:
                pending, self._pending = self._pending, None
            if pending is None:
                return None
            current, row = streamed[-1], k - rows[-1]
            here = np.array(current.q[row])
            goal = np.array(self.arm.ik(pending, pitch=self.pitch, q_near=here, strict=True).q)
            try:
                new = retarget(
                    here,
                    current.dq[row],
                    current.ddq[row],
                    goal,
                    vmax=self.vmax,
                    amax=self.amax,
                    jmax=self.jmax,
                    period=self.period,
                )
            except InvalidArgumentError:  # vmax cannot be kept from this row: try the next
                with self._lock:
                    if self._pending is None:
                        self._pending = pending
                return None
            streamed.append(new)
            rows.append(k)
            point, q_goal, frames = pending, goal, k + new.n_samples
            return np.asarray(new.q)

        report = self.streamer.stream(plan.q, should_stop=check, on_frame=record, replan=replan)
        if report.stop_reason is not None and report.stop_reason.kind is StopKind.STOPPED:
            self._consume_stop()
        if len(streamed) > 1:
            plan = _joined(streamed, rows, self.period)
        reason = report.stop_reason
        if reason is not None and reason.kind is StopKind.FAULT:
            raise JointFault(reason.joints[0], reason.code or 0, report)
        if reason is not None and reason.kind is StopKind.SILENT:
            raise JointsSilent(reason.joints, self.watchdog, report)
        if reason is not None and reason.kind is StopKind.DUPLICATE:
            raise DuplicateNode(reason.joints, report)
        time.sleep(self.settle)
        reached = self.report_angles()
        return CycleResult(
            point,
            start,
            q_goal,
            reached,
            plan,
            report,
            np.array(reported, dtype=np.float64).reshape(-1, 4),
        )

    def _consume_stop(self) -> None:
        """A stop request was acted on: clear it (the monitor's and the streamer's)."""
        self._stop.clear()
        self.streamer._stop.clear()

    def run(
        self,
        targets: Iterable[Any],
        on_frame: Callable[[int, int], None] | None = None,
    ) -> list[CycleResult]:
        """The paper's cycle over every target of a source.

        Args:
            targets: Tool targets [m], each 3 values: a list, a file
                (:func:`targets_from_csv`), a vision system's generator.
            on_frame: Progress callback ``(frame, frames)`` while streaming.

        Returns:
            One :class:`CycleResult` per target, in order; fewer if
            :meth:`stop` was called (the last then says ``StopKind.STOPPED``,
            unless the stop came between moves). A target the arm cannot
            reach gets a result that says why (``moved`` False, ``reason``
            set), the joints stay where they are, and the next target is
            taken from there.

        Each move after a completed one is planned from that move's last
        set-point (``q_command``), not from the reported angles (noise and the
        servo's dead band would make its first step jump); after a stop or
        an unreachable target, from the angles last reported.

        Raises:
            JointLimitError: the joints report a start outside the limits.
            JointFault, JointsSilent, DuplicateNode, BusError: as :meth:`move`.
            Any error, including one the ``targets`` iterable raises, carries
            the results gathered so far as its ``results`` attribute.
        """
        words = "an iterable of targets"
        if isinstance(targets, (str, bytes)):
            raise InvalidArgumentError("targets", words, describe(targets))
        try:
            source = iter(targets)
        except TypeError as exc:  # not iterable (a number, a 0-d array)
            raise InvalidArgumentError("targets", words, describe(targets)) from exc
        as_callable(on_frame, "on_frame", optional=True)
        results: list[CycleResult] = []
        try:
            self._cycle(source, on_frame, results)
        except Exception as error:
            error.results = results  # type: ignore[attr-defined]
            raise
        return results

    def _cycle(
        self,
        source: Iterator[Any],
        on_frame: Callable[[int, int], None] | None,
        results: list[CycleResult],
    ) -> None:
        """The loop of :meth:`run`, appending to ``results`` as it goes."""
        q = self.report_angles()
        for target in source:
            if self._stop.is_set():
                self._consume_stop()
                break
            try:
                result = self._move(target, q, on_frame)
            except UnreachableTarget as error:
                results.append(CycleResult.unreachable(target, q, error, self.period))
                continue
            results.append(result)
            if result.stream.stop_reason is not None:
                break
            # from the last set-point sent: a reported angle (noise, dead band) would jump
            q = result.q_command if result.stream.completed else result.q_reached
