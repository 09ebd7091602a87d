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
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError, UnreachableTarget
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, describe
from ..cucumber import CucumberArm
from ..ik import numeric_ik
from ..model import Arm
from ._clock import CAN_PERIOD, MAX_CLOCK_SAMPLES, controller_clock
from ._cycloid import cycloidal
from ._trajectory import Trajectory

__all__ = ["line_move", "rate_limits"]

_NOMINAL_SAMPLES = 129  # tau grid on which the shortest duration is estimated
_PITCH_TOLERANCE = 1e-9  # [rad] q_start's pitch must equal the line's


def rate_limits(arm: Arm, vmax: Any, amax: Any) -> tuple[FloatArray, FloatArray]:
    """Velocity and acceleration limits per joint: given ones, else the arm's.

    Args:
        arm: The arm (its ``velocity_limit``, ``acceleration_limit``).
        vmax: Velocity limits [rad/s] > 0, a scalar or ``(n,)``, or None.
        amax: Acceleration limits [rad/s^2] > 0, a scalar or ``(n,)``, or None.

    Returns:
        ``(vmax, amax)``, each of shape ``(n,)``.

    Raises:
        InvalidArgumentError: a limit that is not > 0 and finite (or too small
            for a finite duration), or of the wrong shape.
    """
    out = []
    for name, value, default in (
        ("vmax", vmax, arm.velocity_limit),
        ("amax", amax, arm.acceleration_limit),
    ):
        array = as_float_array(default if value is None else value, name)
        if array.ndim > 1 or (array.ndim == 1 and array.shape[0] != arm.n):
            raise InvalidArgumentError(
                name, f"a scalar or shape ({arm.n},)", f"shape {array.shape}"
            )
        # Below ~1e-300 a duration of a radian overflows: a unit mistake, refused here.
        if not (array >= 1e-300).all():
            raise InvalidArgumentError(name, "limits > 1e-300 and finite", repr(array.tolist()))
        out.append(np.broadcast_to(array, (arm.n,)).copy())
    return out[0], out[1]


def _refuse(error: Exception, sample: int | None, time: float | None, fraction: float) -> Exception:
    """Attach where on the segment a refusal happened (``sample``, ``time``, ``fraction``)."""
    for name, value in (("sample", sample), ("time", time), ("fraction", fraction)):
        setattr(error, name, value)
    return error


def _cucumber_path(
    arm: CucumberArm, points: FloatArray, delta: FloatArray, q_start: FloatArray, pitch: float
) -> tuple[FloatArray, FloatArray, FloatArray, int | None, str]:
    """Batch IK of the samples and the path derivatives in closed form.

    With the pitch fixed, the waist follows ``atan2(y, x)`` and the shoulder
    and elbow solve the planar two-link problem of the wrist point
    ``(r - l4 cos pitch, z - l1 - l4 sin pitch)``; the wrist is
    ``pitch - theta2 - theta3``. Differentiating these along the line gives
    ``q_s`` and ``q_ss`` without a Jacobian solve.

    Returns:
        ``(q, q_s, q_ss, first_bad, why)``: ``first_bad`` the first sample the
        IK did not solve or that is singular, else None.
    """
    # The default branch order is the fast path; it is q_start's branch when its first
    # sample is q_start. Otherwise the nearest branch to q_start is asked for.
    solution = arm.ik(points, pitch=pitch)
    if not (solution.ok[0] and np.abs(solution.q[0] - q_start).max() <= 1e-9):
        solution = arm.ik(points, pitch=pitch, q_near=q_start)
    bad = ~np.asarray(solution.ok)
    q = np.array(solution.q)
    _, l2, l3, _ = arm.lengths
    x, y = points[:, 0], points[:, 1]
    dx, dy, dz = (float(v) for v in delta)
    t1, t2, t3 = q[:, 0], q[:, 1], q[:, 2]
    c1, s1 = np.cos(t1), np.sin(t1)
    r = x * c1 + y * s1  # signed: the back branch has r < 0
    s3 = np.sin(t3)
    singular = ~bad & ((np.abs(r) < 1e-9) | (np.abs(s3) < 1e-9))
    with np.errstate(divide="ignore", invalid="ignore"):
        rho2 = x * x + y * y
        n = x * dy - y * dx
        t1_s = n / rho2
        t1_ss = -2.0 * n * (x * dx + y * dy) / (rho2 * rho2)
        r_s = (x * dx + y * dy) / r
        r_ss = (dx * dx + dy * dy - r_s * r_s) / r
        c2, s2 = np.cos(t2), np.sin(t2)
        c23, s23 = np.cos(t2 + t3), np.sin(t2 + t3)
        det = l2 * l3 * s3
        # [u_s, w_s] = P [t2_s, t3_s], P = [[-l2 s2 - l3 s23, -l3 s23], [l2 c2 + l3 c23, l3 c23]]
        p11, p12 = -l2 * s2 - l3 * s23, -l3 * s23
        p21, p22 = l2 * c2 + l3 * c23, l3 * c23
        t2_s = (p22 * r_s - p12 * dz) / det
        t3_s = (-p21 * r_s + p11 * dz) / det
        t23_s = t2_s + t3_s
        # Second derivative: P [t2_ss, t3_ss] = [u_ss, w_ss] - (the centripetal terms).
        cu = -l2 * c2 * t2_s * t2_s - l3 * c23 * t23_s * t23_s
        cw = -l2 * s2 * t2_s * t2_s - l3 * s23 * t23_s * t23_s
        bu, bw = r_ss - cu, -cw
        t2_ss = (p22 * bu - p12 * bw) / det
        t3_ss = (-p21 * bu + p11 * bw) / det
    q_s = np.stack([t1_s, t2_s, t3_s, -t23_s], axis=-1)
    q_ss = np.stack([t1_ss, t2_ss, t3_ss, -(t2_ss + t3_ss)], axis=-1)
    first: int | None = None
    why = ""
    failed = bad | singular | ~np.isfinite(q_s).all(axis=-1) | ~np.isfinite(q_ss).all(axis=-1)
    if failed.any():
        first = int(np.argmax(failed))
        if bad[first]:
            why = "ik"
        else:
            why = (
                "the arm is singular there (on the base axis or stretched out): "
                "the joint speeds along the line are unbounded"
            )
    return q, q_s, q_ss, first, why


def _numeric_samples(
    arm: Arm, points: FloatArray, rotation: FloatArray | None, q_start: FloatArray
) -> tuple[FloatArray, int | None]:
    """IK of every sample for any arm: numerical, each seeded by the one before.

    The one place to switch to a batched ``Arm.ik`` once it exists.

    Returns:
        ``(q, first_bad)``: ``first_bad`` the first sample that did not
        converge, else None.
    """
    q = np.empty((points.shape[0], arm.n))
    previous = q_start
    for k, point in enumerate(points):
        if rotation is None:
            target: FloatArray = point
        else:
            target = np.eye(4)
            target[:3, :3], target[:3, 3] = rotation, point
        result = numeric_ik(arm.model, target, arm.tool_frame_id, q0=previous, restarts=0)
        if not result.converged:
            return q, k
        q[k] = previous = np.array(result.q)
    return q, None


def _generic_path(
    arm: Arm, points: FloatArray, s: FloatArray, q_start: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, int | None, str]:
    """Numerical IK of the samples; path derivatives by differences in ``s``.

    An arm of six or more joints holds the tool's orientation at q_start's;
    a smaller one controls the tool position only.
    """
    rotation = np.array(arm.fk(q_start)[:3, :3]) if arm.n >= 6 else None
    q, first = _numeric_samples(arm, points, rotation, q_start)
    if first is not None or q.shape[0] < 3:
        zero = np.zeros_like(q)
        return q, zero, zero, first, "the numerical IK did not converge there"
    q_s = np.gradient(q, s, axis=0, edge_order=2)
    q_ss = np.gradient(q_s, s, axis=0, edge_order=2)
    return q, q_s, q_ss, None, ""


def _path(
    arm: Arm,
    points: FloatArray,
    delta: FloatArray,
    s: FloatArray,
    q_start: FloatArray,
    pitch: float,
) -> tuple[FloatArray, FloatArray, FloatArray, int | None, str]:
    if isinstance(arm, CucumberArm):
        return _cucumber_path(arm, points, delta, q_start, pitch)
    return _generic_path(arm, points, s, q_start)


def _branch_jump(q: FloatArray, q_s: FloatArray, s: FloatArray) -> int | None:
    """First sample where q leaves the branch it started on (a jump the path cannot make)."""
    if q.shape[0] < 2:
        return None
    step = np.diff(q, axis=0)
    predicted = 0.5 * (q_s[1:] + q_s[:-1]) * np.diff(s)[:, None]
    jump = np.abs(step - predicted).max(axis=-1) > 1e-3 + 0.5 * np.abs(predicted).max(axis=-1)
    return int(np.argmax(jump)) + 1 if jump.any() else None


def _law(p0: FloatArray, goal: FloatArray, duration: float, t: FloatArray) -> Trajectory:
    """The cycloid's s, ds/dt, d2s/dt2 (column 0) and the tool points (columns 1-3)."""
    return cycloidal(np.concatenate([[0.0], p0]), np.concatenate([[1.0], goal]), duration, t)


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
) -> Trajectory:
    """Move the tool point on the straight segment from ``FK(q_start)`` to ``goal``.

    Along the segment the tool follows the cycloid's rest-to-rest time law,
    sampled on the controller clock; every sample is solved by the IK
    (branch-continuous with ``q_start``), so the tool is on the line at every
    sample to the IK's accuracy. The cucumber arm holds the wrist pitch; an
    arm of six or more joints holds the tool orientation of ``q_start``; a
    smaller arm controls the position only.

    Args:
        arm: The arm; a :class:`cukekin.CucumberArm` uses its batch closed
            form, any other :class:`cukekin.Arm` a warm-started numerical IK.
        q_start: Start configuration [rad], shape ``(n,)``, inside the limits.
        goal: End of the segment, tool position in the base frame [m], ``(3,)``.
        duration: Duration [s] > 0, rounded up to whole periods; None for the
            shortest within ``vmax`` and ``amax``.
        vmax: Joint velocity limits [rad/s], a scalar or ``(n,)``; None for
            the arm's ``velocity_limit``.
        amax: Joint acceleration limits [rad/s^2]; None for the arm's
            ``acceleration_limit``.
        period: Clock period [s] (10 ms, the CAN period, by default).
        pitch: The cucumber arm's theta2 + theta3 + theta4 along the line
            [rad]; it must be q_start's (0 for any other arm).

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
        InvalidArgumentError: a ``duration`` too short for the limits (the
            message gives the shortest), bad limits, period, pitch.
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm", describe(arm))
    start = arm.require_within_limits(q_start, "q_start")
    if start.shape != (arm.n,):
        raise InvalidArgumentError("q_start", f"shape ({arm.n},)", f"shape {start.shape}")
    end = as_float_array(goal, "goal", last=3)
    if end.shape != (3,):
        raise InvalidArgumentError("goal", "a position of shape (3,) [m]", f"shape {end.shape}")
    period = as_float(period, "period", positive=True)
    pitch = as_float(pitch, "pitch")
    if duration is not None:
        duration = as_float(duration, "duration", positive=True)
    v_lim, a_lim = rate_limits(arm, vmax, amax)
    if isinstance(arm, CucumberArm):
        own = float(start[1] + start[2] + start[3])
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
    p0 = np.array(arm.fk(start)[:3, 3])
    delta = end - p0
    if not np.any(delta):  # a standstill: held exactly where the arm is
        t, total = controller_clock(period if duration is None else duration, period)
        still = np.broadcast_to(start, (t.size, arm.n))
        zero = np.zeros_like(still)
        return Trajectory(
            t,
            still,
            zero,
            zero,
            joint_names=arm.joint_names,
            positions=np.broadcast_to(p0, (t.size, 3)),
            waypoint_times=np.array([0.0, total]),
        )
    if duration is None:
        duration = _shortest(arm, start, p0, end, delta, pitch, v_lim, a_lim, period)
    return _sampled(arm, start, p0, end, delta, pitch, duration, v_lim, a_lim, period, True)


def _shortest(
    arm: Arm,
    start: FloatArray,
    p0: FloatArray,
    end: FloatArray,
    delta: FloatArray,
    pitch: float,
    v_lim: FloatArray,
    a_lim: FloatArray,
    period: float,
) -> float:
    """The shortest duration within the limits, estimated on a tau grid (whole periods)."""
    tau = np.linspace(0.0, 1.0, _NOMINAL_SAMPLES)
    law = _law(p0, end, 1.0, tau)
    points = law.q[:, 1:]
    q, q_s, q_ss, first, why = _path(arm, points, delta, law.q[:, 0], start, pitch)
    if first is None:
        first = _branch_jump(q, q_s, law.q[:, 0])
        why = "the IK branch of q_start ends there (a joint would jump)"
    if first is not None:
        fraction = float(law.q[first, 0])
        if why == "ik" and first > 0 and isinstance(arm, CucumberArm):
            fraction, point = _boundary(arm, p0, delta, float(law.q[first - 1, 0]), fraction, pitch)
            points = points.copy()
            points[first] = point
        _raise_at(arm, points, q, first, why, None, None, fraction, pitch)
    dq, ddq = _rates(law, q_s, q_ss)  # at T = 1 s: dq scales as 1/T, ddq as 1/T^2
    with np.errstate(over="ignore"):
        needed = max(
            float((np.abs(dq) / v_lim).max()), math.sqrt(float((np.abs(ddq) / a_lim).max()))
        )
    ticks = math.ceil(needed / period - 1e-9)
    if not ticks < MAX_CLOCK_SAMPLES:
        raise InvalidArgumentError(
            "vmax", f"limits that allow a line within {MAX_CLOCK_SAMPLES} periods", f"{needed!r} s"
        )
    return max(1, ticks) * period


def _sampled(
    arm: Arm,
    start: FloatArray,
    p0: FloatArray,
    end: FloatArray,
    delta: FloatArray,
    pitch: float,
    duration: float,
    v_lim: FloatArray,
    a_lim: FloatArray,
    period: float,
    given: bool,
) -> Trajectory:
    """Sample the line on the clock; stretch (shortest) or refuse (given) past the limits."""
    for _ in range(8):
        t, total = controller_clock(duration, period)
        law = _law(p0, end, total, t)
        points, s = law.q[:, 1:], law.q[:, 0]
        q, q_s, q_ss, first, why = _path(arm, points, delta, s, start, pitch)
        if first is None:
            first = _branch_jump(q, q_s, s)
            why = "the IK branch of q_start ends there (a joint would jump)"
        if first is not None:
            _raise_at(arm, points, q, first, why, first, float(t[first]), float(s[first]), pitch)
        dq, ddq = _rates(law, q_s, q_ss)
        q[0] = start  # exactly where the arm is
        ratio = max(
            float((np.abs(dq) / v_lim).max()), math.sqrt(float((np.abs(ddq) / a_lim).max()))
        )
        if ratio <= 1.0 + 1e-9:
            return Trajectory(
                t,
                q,
                dq,
                ddq,
                joint_names=arm.joint_names,
                positions=points,
                waypoint_times=np.array([0.0, total]),
            )
        if given:
            raise InvalidArgumentError(
                "duration",
                f"at least {math.ceil(total * ratio / period - 1e-9) * period!r} s "
                "to keep every joint within vmax and amax",
                repr(duration),
            )
        duration = math.ceil(total * ratio * (1.0 + 1e-9) / period) * period
    raise InvalidArgumentError("vmax", "limits a line can be timed for", "no duration found")


def _boundary(
    arm: CucumberArm, p0: FloatArray, delta: FloatArray, good: float, bad: float, pitch: float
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
    where = f"{fraction:.6f} of the way along the line" + (
        "" if sample is None else f", sample {sample} (t = {time!r} s)"
    )
    point = points[first]
    if why == "ik" and isinstance(arm, CucumberArm):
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
