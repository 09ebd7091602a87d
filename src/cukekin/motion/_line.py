"""Straight tool lines: the cycloid's time law along a segment, every sample solved by IK.

The tool point follows ``p(t) = p0 + (goal - p0) s(tau)`` with the paper's
cycloidal ``s`` (its Eq. (14)), so the line starts and stops at rest without a
jerk, as the joint moves do. Each sample's joints come from the IK: the batch
closed form for the cucumber arm (wrist pitch held), a warm-started numerical
IK sample by sample for any other arm. The joint velocities and accelerations
follow from the path's derivatives ``q_s = dq/ds`` and ``q_ss = d2q/ds2`` by
the chain rule::

    dq = q_s ds/dt,     ddq = q_ss (ds/dt)^2 + q_s d2s/dt2

``q_s`` and ``q_ss`` depend on the geometry only, so velocities scale with
1/T and accelerations with 1/T^2: the shortest duration within the limits is
found on a coarse grid and confirmed on the controller's samples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import pinocchio as pin

from .._core.motion import PLAN_OK, PLAN_TOO_LONG, path_plan
from .._errors import InvalidArgumentError, PlanningFailed, ShapeError, UnreachableTarget
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_transform, describe
from ..collision import CollisionChecker
from ..cucumber import CucumberArm
from ..model import Arm
from ._clock import CAN_PERIOD, MAX_CLOCK_SAMPLES, clock_overrun, controller_clock, whole_ticks
from ._cycloid import cycloidal
from ._line_path import PathSamples, branch_jump, path
from ._trajectory import Trajectory
from ._via import limits

__all__ = [
    "TIME_LAWS",
    "TimeLaw",
    "check_checker",
    "line_move",
    "rate_limits",
    "require_free",
    "require_rate_bound",
]

TimeLaw = Literal["cycloid", "time-optimal"]
"""A move's time law: the paper's cycloid, or the fastest within the limits."""
TIME_LAWS: tuple[str, ...] = ("cycloid", "time-optimal")
_TOPP_POINTS = 401  # grid of the line's parameter for the time-optimal law

_NOMINAL_SAMPLES = 129  # tau grid on which the shortest duration is estimated
_PITCH_TOLERANCE = 1e-9  # [rad] q_start's pitch must equal the line's


def rate_limits(arm: Arm, vmax: Any, amax: Any) -> tuple[FloatArray, FloatArray]:
    """Velocity and acceleration limits per joint: given ones, else the arm's.

    An infinite limit means "no limit" (a URDF has no acceleration limits):
    it is kept as inf. :func:`require_rate_bound` refuses it where a finite
    one is needed.

    Args:
        arm: The arm (its ``velocity_limit``, ``acceleration_limit``).
        vmax: Velocity limits [rad/s] > 0, a scalar or ``(n,)``, or None.
        amax: Acceleration limits [rad/s^2] > 0, a scalar or ``(n,)``, or None.

    Returns:
        ``(vmax, amax)``, each of shape ``(n,)``.

    Raises:
        InvalidArgumentError: a limit that is NaN or not > 0 (or too small
            for a finite duration), or of the wrong shape.
    """
    out = []
    for name, value, default in (
        ("vmax", vmax, arm.velocity_limit),
        ("amax", amax, arm.acceleration_limit),
    ):
        array = as_float_array(default if value is None else value, name, finite=False)
        if array.ndim > 1 or (array.ndim == 1 and array.shape[0] != arm.n):
            raise InvalidArgumentError(
                name, f"a scalar or shape ({arm.n},)", f"shape {array.shape}"
            )
        # Below ~1e-300 a duration of a radian overflows: a unit mistake, refused here.
        if not (array >= 1e-300).all():
            raise InvalidArgumentError(
                name, "limits > 1e-300 (inf for none), not NaN", repr(array.tolist())
            )
        out.append(np.broadcast_to(array, (arm.n,)).copy())
    return out[0], out[1]


def require_rate_bound(v_lim: FloatArray, a_lim: FloatArray, what: str, both: bool) -> None:
    """Refuse infinite limits where a finite one is needed (the shortest duration).

    Args:
        v_lim: Velocity limits [rad/s], shape ``(n,)``.
        a_lim: Acceleration limits [rad/s^2], shape ``(n,)``.
        what: What needs them, for the message ("the shortest duration").
        both: Whether both must be finite (the time-optimal law); else one
            of the two per joint is enough.

    Raises:
        InvalidArgumentError: naming ``vmax`` or ``amax``, the keyword to pass.
    """
    for name, limit, other in (("amax", a_lim, v_lim), ("vmax", v_lim, a_lim)):
        missing = ~np.isfinite(limit) & (True if both else ~np.isfinite(other))
        if missing.any():
            joints = [int(j) for j in np.flatnonzero(missing)]
            raise InvalidArgumentError(
                name,
                f"finite limits for {what} (the arm has none for joints {joints}): "
                f"pass {name}=..., or give a duration",
                repr(limit.tolist()),
            )


def _refuse(error: Exception, sample: int | None, time: float | None, fraction: float) -> Exception:
    """Attach where on the segment a refusal happened (``sample``, ``time``, ``fraction``)."""
    for name, value in (("sample", sample), ("time", time), ("fraction", fraction)):
        setattr(error, name, value)
    return error


def _law(p0: FloatArray, goal: FloatArray, duration: float, t: FloatArray) -> Trajectory:
    """The cycloid's s, ds/dt, d2s/dt2 (column 0) and the tool points (columns 1-3)."""
    try:
        return cycloidal(np.concatenate([[0.0], p0]), np.concatenate([[1.0], goal]), duration, t)
    except InvalidArgumentError as exc:  # the segment's rates overflow float64
        raise InvalidArgumentError(
            "goal", "a segment whose rates fit in float64 [m]", repr(goal.tolist())
        ) from exc


def _rates(law: Trajectory, q_s: FloatArray, q_ss: FloatArray) -> tuple[FloatArray, FloatArray]:
    s_t, s_tt = law.dq[:, :1], law.ddq[:, :1]
    return q_s * s_t, q_ss * s_t * s_t + q_s * s_tt


def line_move(
    arm: Arm,
    q_start: ArrayLike,
    goal: ArrayLike,
    *,
    duration: float | None = None,
    vmax: ArrayLike | None = None,
    amax: ArrayLike | None = None,
    period: float = CAN_PERIOD,
    pitch: float = 0.0,
    jmax: ArrayLike | None = None,
    law: TimeLaw = "cycloid",
    checker: CollisionChecker | None = None,
) -> Trajectory:
    """Move the tool point on the straight segment from ``FK(q_start)`` to ``goal``.

    Along the segment the tool follows the cycloid's rest-to-rest time law,
    sampled on the controller clock; every sample is solved by the IK
    (branch-continuous with ``q_start``), so the tool is on the line at every
    sample to the IK's accuracy. The cucumber arm holds the wrist pitch; an
    arm of six or more joints holds the tool orientation of ``q_start``, or,
    given a pose goal, turns it to the goal's on SO(3) by the same time law
    (``R(s) = R0 exp(s log(R0^T R_goal))``, the shortest rotation); a smaller
    arm controls the position only.

    An infinite limit (a URDF arm has no acceleration limits) means no
    limit; the shortest duration needs, per joint, a finite ``vmax`` or
    ``amax``, and the time-optimal law both.

    Args:
        arm: The arm; a :class:`cukekin.CucumberArm` uses its batch closed
            form, any other :class:`cukekin.Arm` a warm-started numerical IK.
        q_start: Start configuration [rad], shape ``(n,)``, inside the limits.
        goal: End of the segment, tool position in the base frame [m], ``(3,)``;
            or, for an arm of 6 or more joints, a pose: a 4x4 transform of the
            tool in the base frame [m] or a ``pinocchio.SE3``.
        duration: Duration [s] > 0, rounded up to whole periods; None for the
            shortest within ``vmax`` and ``amax``.
        vmax: Joint velocity limits [rad/s], a scalar or ``(n,)`` (inf for
            none); None for the arm's ``velocity_limit``.
        amax: Joint acceleration limits [rad/s^2] (inf for none); None for
            the arm's ``acceleration_limit``.
        period: Clock period [s] (10 ms, the CAN period, by default).
        pitch: The cucumber arm's theta2 + theta3 + theta4 along the line
            [rad]; it must be q_start's (0 for any other arm).
        jmax: Joint jerk limits [rad/s^3] for the time-optimal law, a scalar
            or ``(n,)``; None for none. The jerk is the finite difference of
            the sampled accelerations.
        law: ``"cycloid"`` (the paper's, as above) or ``"time-optimal"``:
            the fastest motion along the same line within ``vmax`` and
            ``amax`` (and ``jmax``), by the TOPP kernel (``duration`` must
            then be None).
        checker: A :class:`cukekin.CollisionChecker` of this arm: the line is
            checked against its scene between the samples too; None for no check.

    Returns:
        A :class:`Trajectory` with ``positions`` (the tool points on the
        segment [m]), the arm's joint names and ``waypoint_times`` ``[0, T]``.

    Raises:
        UnreachableTarget: a sample leaves the workspace or every solution
            there leaves a joint limit, the line passes a singularity, or the
            IK branch of ``q_start`` ends; the error's ``sample`` (clock index,
            or None when no duration was given), ``time`` [s] and ``fraction``
            (of the segment, 0..1) say where.
        JointLimitError: ``q_start`` is outside the limits.
        PlanningFailed: the line collides (the message names the sample, its
            time and the pair; ``pair`` holds the pair).
        InvalidArgumentError: a ``duration`` too short for the limits (the
            message gives the shortest), bad limits, period, pitch, checker;
            no duration and no finite limit to find the shortest (the message
            names the keyword to pass); a pose goal for fewer than 6 joints.
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm", describe(arm))
    check_checker(checker, arm)
    move = _line_move(arm, q_start, goal, duration, vmax, amax, period, pitch, jmax, law)
    if checker is not None:
        require_free(checker, move, "the line")
    return move


def check_checker(checker: object, arm: Arm) -> None:
    """Refuse a checker that is not a CollisionChecker of ``arm`` (None passes)."""
    if checker is None:
        return
    if not isinstance(checker, CollisionChecker):
        raise InvalidArgumentError("checker", "a CollisionChecker or None", describe(checker))
    if checker.arm is not arm:
        raise InvalidArgumentError("checker", "a CollisionChecker of this arm", repr(checker))


def require_free(checker: CollisionChecker, move: Trajectory, what: str) -> None:
    """Raise PlanningFailed when ``move`` collides (between its samples too)."""
    report = checker.check(move)
    if not report.ok:
        raise PlanningFailed(
            f"{what} collides at sample {report.sample} (t = {report.time:.3f} s"
            f"{', between samples' if report.between else ''})",
            report.pair,
        )


@dataclass(frozen=True)
class _Segment:
    """A line to time: the arm, its start, the tool's segment, its turn and the limits.

    Attributes:
        arm: The arm.
        start: q_start [rad], shape ``(n,)``.
        p0: The tool point at ``start`` [m], ``(3,)``.
        end: The segment's end [m], ``(3,)``.
        delta: ``end - p0`` [m].
        pitch: The cucumber arm's held pitch [rad] (0 for any other arm).
        turn: ``(R0, w)`` for a pose goal: the orientation along the line is
            ``R0 exp(s [w])`` (the goal's is ``R0 exp([w])``); None to hold
            q_start's (6 or more joints) or leave it free.
        v_lim: Velocity limits [rad/s], ``(n,)`` (inf: none).
        a_lim: Acceleration limits [rad/s^2], ``(n,)`` (inf: none).
        period: Clock period [s].
    """

    arm: Arm
    start: FloatArray
    p0: FloatArray
    end: FloatArray
    delta: FloatArray
    pitch: float
    turn: tuple[FloatArray, FloatArray] | None
    v_lim: FloatArray
    a_lim: FloatArray
    period: float

    def solve(self, points: FloatArray, s: FloatArray) -> PathSamples:
        """Joints and path derivatives at the samples ``points`` (parameters ``s``)."""
        return path(self.arm, points, self.delta, s, self.start, self.pitch, self.turn)

    def solve_continuous(self, points: FloatArray, s: FloatArray) -> PathSamples:
        """As :meth:`solve`, with a jump to another IK branch as the first bad sample."""
        q, q_s, q_ss, first, why = self.solve(points, s)
        if first is None:
            first = branch_jump(q, q_s, s)
            why = "the IK branch of q_start ends there (a joint would jump)"
        return q, q_s, q_ss, first, why

    def trajectory(
        self, t: FloatArray, q: FloatArray, dq: FloatArray, ddq: FloatArray, s: FloatArray
    ) -> Trajectory:
        return Trajectory(
            t,
            q,
            dq,
            ddq,
            joint_names=self.arm.joint_names,
            positions=self.p0 + s[:, None] * self.delta,
            waypoint_times=np.array([0.0, t[-1]]),
        )


def _goal(arm: Arm, goal: Any) -> tuple[FloatArray, FloatArray | None]:
    """The segment's end [m] and, for a pose goal, the goal's rotation."""
    if isinstance(goal, pin.SE3):
        goal = goal.homogeneous
    try:
        shape = np.shape(goal) if isinstance(goal, (np.ndarray, list, tuple)) else None
    except ValueError:  # ragged: refused as a position below
        shape = None
    if shape == (4, 4):
        if arm.n < 6:
            raise InvalidArgumentError(
                "goal",
                f"a position (3,) [m] for an arm of {arm.n} joints (a pose goal needs 6 or more)",
                "a 4x4 pose",
            )
        pose = as_transform(goal, "goal")
        return np.array(pose[:3, 3]), np.array(pose[:3, :3])
    end = as_float_array(goal, "goal", last=3, expected="a position (3,) [m] or a 4x4 pose")
    if end.shape != (3,):
        raise InvalidArgumentError(
            "goal", "a position of shape (3,) [m] or a 4x4 pose", f"shape {end.shape}"
        )
    return end, None


def _line_move(
    arm: Arm,
    q_start: ArrayLike,
    goal: ArrayLike,
    duration: float | None,
    vmax: ArrayLike | None,
    amax: ArrayLike | None,
    period: float,
    pitch: float,
    jmax: ArrayLike | None,
    law: TimeLaw,
) -> Trajectory:
    start = arm.require_within_limits(q_start, "q_start")
    if start.shape != (arm.n,):
        raise InvalidArgumentError("q_start", f"shape ({arm.n},)", f"shape {start.shape}")
    end, rotation = _goal(arm, goal)
    period = as_float(period, "period", positive=True)
    pitch = as_float(pitch, "pitch")
    if duration is not None:
        duration = as_float(duration, "duration", positive=True)
    v_lim, a_lim = rate_limits(arm, vmax, amax)
    if law not in TIME_LAWS:
        raise InvalidArgumentError("law", f"one of {list(TIME_LAWS)}", repr(law))
    if law == "cycloid" and jmax is not None:
        # The cycloid's jerk is set by its duration alone: a jmax it ignored would be a lie.
        raise InvalidArgumentError(
            "jmax",
            "None with law='cycloid' (pass law='time-optimal' to limit the jerk)",
            repr(jmax),
        )
    j_lim = None if jmax is None else limits(jmax, "jmax", arm.n)
    if law == "time-optimal" and duration is not None:
        raise InvalidArgumentError(
            "duration", "None with law='time-optimal' (it takes the shortest)", repr(duration)
        )
    if isinstance(arm, CucumberArm):
        own = arm.pitch_of(start)
        if abs(own - pitch) > _PITCH_TOLERANCE:
            raise InvalidArgumentError(
                "pitch",
                f"q_start's pitch theta2 + theta3 + theta4 = {own!r} rad (a line holds it)",
                repr(pitch),
            )
    elif pitch != 0.0:
        raise InvalidArgumentError(
            "pitch", "0.0 for an arm other than the cucumber arm", repr(pitch)
        )
    frame = arm.fk(start)
    p0 = np.array(frame[:3, 3])
    turn = None
    if rotation is not None:
        r0 = np.array(frame[:3, :3])
        turn = (r0, np.array(pin.log3(r0.T @ rotation)))
    seg = _Segment(arm, start, p0, end, end - p0, pitch, turn, v_lim, a_lim, period)
    if not np.any(seg.delta) and (turn is None or not np.any(turn[1])):
        # A standstill: held exactly where the arm is.
        t, _ = controller_clock(period if duration is None else duration, period)
        still = np.broadcast_to(start, (t.size, arm.n))
        zero = np.zeros_like(still)
        return seg.trajectory(t, still, zero, zero, np.zeros(t.size))
    if law == "time-optimal":
        require_rate_bound(v_lim, a_lim, "the time-optimal law", both=True)
        return _time_optimal(seg, j_lim)
    if duration is None:
        require_rate_bound(v_lim, a_lim, "the shortest duration", both=False)
        return _sampled(seg, _shortest(seg), False)
    return _sampled(seg, duration, True)


def _shortest(seg: _Segment) -> float:
    """The shortest duration within the limits, estimated on a tau grid (whole periods)."""
    needed = _needed(seg)
    ticks = int(whole_ticks(needed, seg.period)) if math.isfinite(needed) else MAX_CLOCK_SAMPLES
    if not ticks < MAX_CLOCK_SAMPLES:
        raise InvalidArgumentError(
            "vmax", f"limits that allow a line within {MAX_CLOCK_SAMPLES} periods", f"{needed!r} s"
        )
    return max(1, ticks) * seg.period


def _needed(seg: _Segment) -> float:
    """The shortest duration [s] within the limits on the tau grid, not rounded to the clock."""
    tau = np.linspace(0.0, 1.0, _NOMINAL_SAMPLES)
    law = _law(seg.p0, seg.end, 1.0, tau)
    points = law.q[:, 1:]
    q, q_s, q_ss, first, why = seg.solve_continuous(points, law.q[:, 0])
    if first is not None:
        fraction = float(law.q[first, 0])
        if why == "ik" and first > 0 and seg.arm.ik_solver.closed_form:
            before = float(law.q[first - 1, 0])
            fraction, point = _boundary(seg.arm, seg.p0, seg.delta, before, fraction, seg.pitch)
            points = points.copy()
            points[first] = point
        _raise_at(seg.arm, points, q, first, why, None, None, fraction, seg.pitch)
    dq, ddq = _rates(law, q_s, q_ss)  # at T = 1 s: dq scales as 1/T, ddq as 1/T^2
    with np.errstate(over="ignore"):
        return max(
            float((np.abs(dq) / seg.v_lim).max()),
            math.sqrt(float((np.abs(ddq) / seg.a_lim).max())),
        )


def _time_optimal(seg: _Segment, j_lim: FloatArray | None) -> Trajectory:
    """The line timed in the core (TOPP law, fit to the clock): ``s`` in [0, 1] along it.

    The core asks for the joints at the clock samples' ``s`` each round of its
    fit; the IK answers them here.
    """
    grid = np.linspace(0.0, 1.0, _TOPP_POINTS)
    q, q_s, q_ss, first, _ = seg.solve_continuous(seg.p0 + grid[:, None] * seg.delta, grid)
    if first is not None:  # the cycloid's pass finds and names the point
        _shortest(seg)
        raise UnreachableTarget(seg.end.tolist(), "the line cannot be solved along its length")

    def along(s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        # Called by the core: what it gets is checked here, so that an IK answering
        # the wrong shape is our error, not the core's bare size check.
        tool = seg.p0 + s[:, None] * seg.delta
        qj, qs, qss, bad, why = seg.solve(tool, s)
        if bad is not None:
            raise UnreachableTarget(tool[bad].tolist(), f"on the line: {why}")
        shape = (s.shape[0], q_s.shape[1])
        parts = []
        for name, part in (("q", qj), ("q_s", qs), ("q_ss", qss)):
            values = np.ascontiguousarray(as_float_array(part, "arm", finite=False))
            if values.shape != shape:
                raise ShapeError(
                    "arm",
                    f"an IK whose {name} along the line is of shape {shape}",
                    f"shape {values.shape}",
                )
            parts.append(values)
        return parts[0], parts[1], parts[2]

    status, s, q, dq, ddq = path_plan(
        grid,
        np.ascontiguousarray(q_s),
        np.ascontiguousarray(q_ss),
        seg.v_lim,
        seg.a_lim,
        j_lim,
        seg.period,
        float(MAX_CLOCK_SAMPLES),
        along,
    )
    if status == PLAN_TOO_LONG:
        raise clock_overrun("more than the clock's samples")
    if status != PLAN_OK:
        raise InvalidArgumentError(
            "vmax",
            "limits that admit a motion along the line, within float64's range",
            f"none found with vmax = {seg.v_lim.tolist()!r}, amax = {seg.a_lim.tolist()!r}",
        )
    q[0], dq[[0, -1]] = seg.start, 0.0
    return seg.trajectory(seg.period * np.arange(s.size, dtype=np.float64), q, dq, ddq, s)


def _sampled(seg: _Segment, duration: float, given: bool) -> Trajectory:
    """Sample the line on the clock; stretch (shortest) or refuse (given) past the limits."""
    period = seg.period
    if given and duration < period * _NOMINAL_SAMPLES:
        # A few clock samples see the law only where it rests (a move of one period has
        # dq = ddq = 0 at both its samples): hold the duration to the law's own peak rates.
        try:
            needed = _needed(seg)
        except UnreachableTarget:  # the clocked pass below names the sample
            needed = 0.0
        if duration * (1.0 + 1e-9) < needed:
            raise InvalidArgumentError(
                "duration",
                f"at least {float(whole_ticks(needed, period)) * period!r} s "
                "to keep every joint within vmax and amax",
                repr(duration),
            )
    for _ in range(8):
        t, total = controller_clock(duration, period)
        if not total > 0.0:  # the clock rounded the move away
            raise InvalidArgumentError(
                "period", f"a period that fits the duration {duration!r} s", repr(period)
            )
        law = _law(seg.p0, seg.end, total, t)
        points, s = law.q[:, 1:], law.q[:, 0]
        q, q_s, q_ss, first, why = seg.solve_continuous(points, s)
        if first is not None:
            _raise_at(
                seg.arm, points, q, first, why, first, float(t[first]), float(s[first]), seg.pitch
            )
        dq, ddq = _rates(law, q_s, q_ss)
        q[0] = seg.start  # exactly where the arm is
        h = np.diff(t)[:, None]
        ratio = max(  # an infinite limit (none) gives 0; the steps between samples count too
            float((np.abs(dq) / seg.v_lim).max()),
            math.sqrt(float((np.abs(ddq) / seg.a_lim).max())),
            float((np.abs(np.diff(q, axis=0)) / h / seg.v_lim).max(initial=0.0)),
            math.sqrt(float((np.abs(np.diff(dq, axis=0)) / h / seg.a_lim).max(initial=0.0))),
        )
        if ratio <= 1.0 + 1e-9:
            return seg.trajectory(t, q, dq, ddq, s)
        if given:
            raise InvalidArgumentError(
                "duration",
                f"at least {float(whole_ticks(total * ratio, period)) * period!r} s "
                "to keep every joint within vmax and amax",
                repr(duration),
            )
        duration = math.ceil(total * ratio * (1.0 + 1e-9) / period) * period
    raise InvalidArgumentError("vmax", "limits a line can be timed for", "no duration found")


def _boundary(
    arm: Arm, p0: FloatArray, delta: FloatArray, good: float, bad: float, pitch: float
) -> tuple[float, FloatArray]:
    """Bisect ``[good, bad]`` (fractions of the segment) for the first unsolvable point."""
    point = p0 + delta * bad
    for _ in range(60):
        middle = 0.5 * (good + bad)
        if not good < middle < bad:
            break
        trial = p0 + delta * middle
        if arm.ik(trial, pitch=pitch).all_ok:
            good = middle
        else:
            bad, point = middle, trial
    return bad, point


def _raise_at(
    arm: Arm,
    points: FloatArray,
    q: FloatArray,
    first: int,
    why: str,
    sample: int | None,
    time: float | None,
    fraction: float,
    pitch: float,
) -> None:
    where = f"{fraction:.6f} of the way along the line from q_start's tool point to goal" + (
        "" if sample is None else f", sample {sample} (t = {time!r} s)"
    )
    point = points[first]
    if why == "ik" and arm.ik_solver.closed_form:
        near = q[first - 1] if first > 0 and np.isfinite(q[first - 1]).all() else None
        try:
            arm.ik(point, pitch=pitch, q_near=near, strict=True)
        except UnreachableTarget as exc:
            error = UnreachableTarget(
                point.tolist(), f"{where}: {exc.reason}", exc.joint, exc.limit
            )
            raise _refuse(error, sample, time, fraction) from exc
        why = "the IK did not solve it"
    raise _refuse(UnreachableTarget(point.tolist(), f"{where}: {why}"), sample, time, fraction)
