"""The upper monitor: the paper's control flow over CAN.

Initialise; wait until all four joints have reported their start angles;
take a target; inverse kinematics; plan a cycloidal move; stream it; collect
the angles the joints report at the end. Then the next target, from there.
"""

from __future__ import annotations

import csv
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._errors import BusError, CukekinError, InvalidArgumentError, JointFault, JointsSilent
from .._typing import FloatArray
from .._validate import as_float, as_float_array, describe
from ..cucumber import DEFAULT_AMAX, DEFAULT_VMAX, CucumberArm
from ..motion import CAN_PERIOD, Trajectory, min_duration, sampled_cycloidal
from ._bus import can_module
from ._protocol import JOINTS, Codec, JointStatus
from ._streamer import SetpointStreamer, StreamReport

__all__ = ["BusStats", "CycleResult", "UpperMonitor", "targets_from_csv"]


@dataclass
class BusStats:
    """What the monitor received that it could not use."""

    statuses: int = 0
    unknown_frames: int = 0
    malformed_frames: int = 0
    counter_gaps: int = 0


@dataclass(frozen=True, eq=False)
class CycleResult:
    """One target through the whole cycle.

    Attributes:
        target: Tool target in the base frame [m], ``(3,)``.
        q_start: Joint angles reported before the move [rad], ``(4,)``.
        q_command: The IK solution, the move's last set-point [rad], ``(4,)``.
        q_reached: Joint angles reported after the move [rad], ``(4,)``.
        trajectory: The streamed plan.
        stream: How the streaming went.
        reported: The joints' latest reported angles as each set-point went
            out [rad], ``(frames_sent, 4)``: the servo's tracking, for plots.
    """

    target: FloatArray
    q_start: FloatArray
    q_command: FloatArray
    q_reached: FloatArray
    trajectory: Trajectory = field(repr=False)
    stream: StreamReport = field(repr=False)
    reported: FloatArray = field(repr=False)

    @property
    def joint_error(self) -> FloatArray:
        """Reached minus commanded [rad], ``(4,)``."""
        return self.q_reached - self.q_command


class _Collector:
    """Reads the monitor's bus in a thread: latest status per joint, bad frames counted."""

    def __init__(self, bus: Any, codec: Codec) -> None:
        self.bus = bus
        self.codec = codec
        self.stats = BusStats()
        self.latest: list[JointStatus | None] = [None] * 4
        self.received_at = [-np.inf] * 4
        self._last_counter: list[int | None] = [None] * 4
        self._cond = threading.Condition()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="monitor-rx", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        can = can_module()
        while not self._stop.is_set():
            try:
                message = self.bus.recv(timeout=0.005)
            except can.CanError:
                time.sleep(0.005)  # a failing bus must not spin this thread
                continue
            if message is None:
                continue
            now = time.perf_counter()
            ids = self.codec.status_ids
            if message.is_extended_id or message.arbitration_id not in ids:
                if message.arbitration_id not in (self.codec.setpoint_id, self.codec.request_id):
                    self.stats.unknown_frames += 1
                continue
            try:
                if len(message.data) != 5:
                    raise ValueError("wrong length")
                status = self.codec.decode_status(message.arbitration_id, bytes(message.data))
            except Exception:  # cantools raises several kinds on a bad payload
                self.stats.malformed_frames += 1
                continue
            j = status.joint
            last = self._last_counter[j]
            if last is not None and status.counter != (last + 1) % 16:
                self.stats.counter_gaps += 1
            self._last_counter[j] = status.counter
            with self._cond:
                self.stats.statuses += 1
                self.latest[j] = status
                self.received_at[j] = now
                self._cond.notify_all()

    def wait_all_after(self, since: float, timeout: float) -> list[JointStatus]:
        """Statuses of all four joints received after ``since``; JointsSilent if not."""
        deadline = time.perf_counter() + timeout
        with self._cond:
            while True:
                missing = [k for k in range(4) if self.received_at[k] <= since]
                if not missing:
                    return [s for s in self.latest if s is not None]
                left = deadline - time.perf_counter()
                if left <= 0:
                    raise JointsSilent([JOINTS[k] for k in missing], timeout)
                self._cond.wait(left)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)


class UpperMonitor:
    """The planning computer of the paper, on a CAN bus.

    Args:
        bus: A ``can.BusABC`` shared by the streamer and the status reader.
        arm: The arm model (IK, limits); the paper's by default.
        period: Set-point period [s].
        vmax: Joint velocity limits for planning [rad/s].
        amax: Joint acceleration limits [rad/s^2].
        pitch: Wrist constraint theta2 + theta3 + theta4 [rad].
        report_timeout: How long to wait for the joints' reports [s].
        settle: Wait after the last set-point before collecting angles [s].
        watchdog: A joint silent this long while streaming stops it [s].
    """

    def __init__(
        self,
        bus: Any,
        arm: CucumberArm | None = None,
        *,
        period: float = CAN_PERIOD,
        vmax: Any = DEFAULT_VMAX,
        amax: Any = DEFAULT_AMAX,
        pitch: float = 0.0,
        report_timeout: float = 1.0,
        settle: float = 0.3,
        watchdog: float = 0.1,
    ) -> None:
        self.arm = arm or CucumberArm()
        self.codec = Codec()
        self.streamer = SetpointStreamer(bus, self.codec, period)
        self.bus = bus
        self.period = self.streamer.period
        min_duration(np.zeros(4), np.zeros(4), vmax, amax)  # validates the limits now
        self.vmax, self.amax = vmax, amax
        self.pitch = as_float(pitch, "pitch")
        self.report_timeout = as_float(report_timeout, "report_timeout", positive=True)
        self.settle = as_float(settle, "settle", nonnegative=True)
        self.watchdog = as_float(watchdog, "watchdog", positive=True)
        self._collector = _Collector(bus, self.codec)
        self._request = 0

    @property
    def stats(self) -> BusStats:
        """Frames received that could not be used, and counter gaps."""
        return self._collector.stats

    def close(self) -> None:
        """Stop the status reader (the bus stays open: it is the caller's)."""
        self._collector.close()

    def __enter__(self) -> UpperMonitor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def report_angles(self, timeout: float | None = None) -> FloatArray:
        """Ask every joint for its angle and wait for all four [rad], ``(4,)``.

        Raises:
            JointsSilent: naming the joints that did not answer in time.
        """
        can = can_module()
        wait = (
            self.report_timeout if timeout is None else as_float(timeout, "timeout", positive=True)
        )
        since = time.perf_counter()
        message = can.Message(
            arbitration_id=self.codec.request_id,
            data=self.codec.encode_request(self._request),
            is_extended_id=False,
        )
        self._request += 1
        try:
            self.bus.send(message, timeout=wait)
        except can.CanError as exc:
            raise BusError(str(exc)) from exc
        statuses = self._collector.wait_all_after(since, wait)
        for status in statuses:
            if status.fault:
                raise JointFault(JOINTS[status.joint], status.fault_code)
        return np.array([s.angle for s in sorted(statuses, key=lambda s: s.joint)])

    def _health(self, started: float) -> Callable[[], str | None]:
        collector = self._collector

        def check() -> str | None:
            now = time.perf_counter()
            for k, status in enumerate(collector.latest):
                if status is not None and status.fault:
                    return f"fault: {JOINTS[k]} code {status.fault_code}"
            if now - started > self.watchdog:
                silent = [
                    JOINTS[k] for k in range(4) if now - collector.received_at[k] > self.watchdog
                ]
                if silent:
                    return "silent: " + ",".join(silent)
            return None

        return check

    def move(
        self,
        target: Any,
        q_start: FloatArray,
        on_frame: Callable[[int, int], None] | None = None,
    ) -> CycleResult:
        """IK, plan and stream one target from ``q_start``; collect the angles reached.

        Raises:
            UnreachableTarget: the IK has no solution in the limits.
            JointFault, JointsSilent: a joint failed mid-stream (streaming stopped).
            BusError: the bus failed (streaming stopped).
        """
        point = as_float_array(target, "target", last=3)
        solution = self.arm.ik(point, pitch=self.pitch, q_near=q_start, strict=True)
        q_goal = np.asarray(solution.q)
        duration = max(float(min_duration(q_start, q_goal, self.vmax, self.amax)), self.period)
        plan = sampled_cycloidal(q_start, q_goal, duration, self.period)
        frames = plan.n_samples
        reported = np.full((frames, 4), np.nan)
        latest = self._collector.latest

        def record(k: int) -> None:
            reported[k] = [np.nan if s is None else s.angle for s in latest]
            if on_frame is not None:
                on_frame(k, frames)

        report = self.streamer.stream(
            plan.q, should_stop=self._health(time.perf_counter()), on_frame=record
        )
        if not report.completed:
            reason = report.stop_reason or "stopped"
            if reason.startswith("fault: "):
                joint, _, code = reason[7:].partition(" code ")
                raise JointFault(joint, int(code), report)
            if reason.startswith("silent: "):
                raise JointsSilent(reason[8:].split(","), self.watchdog, report)
            raise CukekinError(
                f"streaming stopped after {report.frames_sent} of {report.frames_planned} "
                f"set-points: {reason}"
            )
        time.sleep(self.settle)
        reached = self.report_angles()
        return CycleResult(
            point,
            np.asarray(q_start),
            q_goal,
            reached,
            plan,
            report,
            reported[: report.frames_sent],
        )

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
            One :class:`CycleResult` per target.
        """
        q = self.report_angles()
        results = []
        for target in targets:
            result = self.move(target, q, on_frame)
            results.append(result)
            q = result.q_reached
        return results


def targets_from_csv(path: str | Path, units: str = "mm") -> Iterator[FloatArray]:
    """Targets from a CSV file with columns x, y, z (a header row is skipped).

    Args:
        path: The file.
        units: ``"mm"`` (default) or ``"m"``.

    Yields:
        Targets [m], ``(3,)`` each.
    """
    scale = {"mm": 1e-3, "m": 1.0}.get(units)
    if scale is None:
        raise InvalidArgumentError("units", "'mm' or 'm'", describe(units))
    with Path(path).open(newline="") as handle:
        for row in csv.reader(handle):
            if not row or row[0].strip().startswith("#"):
                continue
            try:
                values = [float(v) for v in row[:3]]
            except ValueError:
                continue  # header
            yield as_float_array(values, "target", last=3) * scale
