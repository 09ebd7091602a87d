"""Joint motion through via-points without stopping: time-optimal along a smooth path.

Method: the path is the clamped cubic spline through the waypoints,
parameterised by chord length (src/core/motion/spline.cpp): C2, through every waypoint,
leaving and reaching the ends at rest. Along it the time law is the
time-optimal one under the joint velocity and acceleration limits (the TOPP-RA
reachability kernel in the compiled core, src/core/motion/topp.cpp); with a jerk limit
the law is smoothed and slowed until the jerk, taken as the finite difference
of the 10 ms accelerations, is within it. The samples lie on the controller
clock; the waypoints are passed at the trajectory's ``waypoint_times``, which
fall between ticks in general.

A joint that turns back at a waypoint does so smoothly: it passes the
waypoint moving and turns a little beyond it (the spline's overshoot), which
is what saves the stop. The earlier law (quintic segments that stopped every
joint that turned back) took 1.28x-1.32x as long.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._core.motion import PLAN_OK, PLAN_OVERFLOW, PLAN_TOO_LONG, via_plan
from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, describe
from ..model import Arm
from ._clock import CAN_PERIOD, MAX_CLOCK_SAMPLES, clock_overrun
from ._trajectory import Trajectory

__all__ = ["limits", "via_moves"]

_GRID_PER_SEGMENT = 100  # TOPP grid points per waypoint segment
_GRID_MIN, _GRID_MAX = 300, 4000
_MERGE = 1e-9  # [rad] a waypoint this close to the one before is merged with it


def limits(value: ArrayLike, name: str, joints: int, *, infinite: bool = False) -> FloatArray:
    """Per-joint limits > 0, from a scalar or ``(joints,)``.

    Args:
        value: The limits, a scalar or shape ``(joints,)``.
        name: The keyword they came from (named in errors).
        joints: The joint count.
        infinite: Whether ``inf`` is accepted (it means "no limit").

    Raises:
        ShapeError: not a scalar or ``(joints,)``.
        NonFiniteError: NaN or an infinity, with ``infinite`` False.
        InvalidArgumentError: a limit not > 1e-300 (NaN with ``infinite``).
    """
    array = as_float_array(value, name, finite=not infinite)
    if array.ndim > 1 or (array.ndim == 1 and array.shape[0] != joints):
        raise ShapeError(name, f"a scalar or shape ({joints},)", f"shape {array.shape}")
    out = np.full(joints, float(array)) if array.ndim == 0 else np.array(array)
    if not (out >= 1e-300).all():  # NaN too
        expected = "limits > 1e-300 (inf for none)" if infinite else "limits > 1e-300 and finite"
        raise InvalidArgumentError(name, expected, repr(array.tolist()))
    return out


def _fits_the_clock(
    knots: FloatArray,
    vmax: FloatArray,
    amax: FloatArray,
    jmax: FloatArray | None,
    period: float,
) -> None:
    """Refuse a motion the clock cannot hold, naming the limit (or the period) to blame.

    Each joint must at least get as far from its start as the waypoints take
    it: ``D / vmax``, ``sqrt(2 D / amax)`` and ``cbrt(D / jmax)`` bound the
    duration from below.
    """
    reach = np.abs(knots - knots[0]).max(axis=0)
    with np.errstate(over="ignore", divide="ignore"):
        bounds = {
            "vmax": float((reach / vmax).max()),
            "amax": float(np.sqrt(2.0 * reach / amax).max()),
        }
        if jmax is not None:
            bounds["jmax"] = float(np.cbrt(reach / jmax).max())
    longest = max(bounds.values())
    if longest < MAX_CLOCK_SAMPLES * period:
        return
    # Too long for the controller's own clock: the limits' fault; else the period's.
    name = (
        max(bounds, key=lambda k: bounds[k])
        if longest >= MAX_CLOCK_SAMPLES * CAN_PERIOD
        else "period"
    )
    raise InvalidArgumentError(
        name,
        f"{name} that allows the motion within {MAX_CLOCK_SAMPLES} periods of {period!r} s",
        f"a motion of at least {longest!r} s",
    )


def via_moves(
    waypoints: ArrayLike,
    *,
    arm: Arm | None = None,
    vmax: ArrayLike | None = None,
    amax: ArrayLike | None = None,
    jmax: ArrayLike | None = None,
    period: float = CAN_PERIOD,
    joint_names: tuple[str, ...] = (),
) -> Trajectory:
    """Joint motion through ``waypoints``, at rest only at the first and the last.

    Time-optimal along the clamped cubic spline through the waypoints (see the
    module's docstring): q passes every waypoint; dq and ddq are continuous
    and within the limits at every sample and in every finite difference of
    the samples; with ``jmax`` so is the jerk ``diff(ddq) / period``.

    Args:
        waypoints: Joint angles [rad], shape ``(K, J)``, K >= 2. A waypoint
            within 1e-9 rad of the one before is merged with it (the last
            one is kept exactly).
        arm: The arm that will run it, or None. With it the limits default
            to the arm's, the joints take its names, every waypoint must lie
            inside its joint range, and no sample leaves that range (where
            the smooth path would, the motion stops at each waypoint).
        vmax: Joint velocity limits [rad/s] > 0, a scalar or ``(J,)``; None
            for the arm's (needed without an arm). ``inf`` is no limit.
        amax: Joint acceleration limits [rad/s^2] > 0, a scalar or ``(J,)``;
            None for the arm's (needed without an arm). ``inf`` is no limit;
            every joint needs a finite ``vmax`` or ``amax``.
        jmax: Joint jerk limits [rad/s^3] > 0, a scalar or ``(J,)``; None (or
            ``inf``) for no jerk limit.
        period: Clock period [s].
        joint_names: Names for the trajectory's joints (default
            ``joint1`` .. ``jointJ``).

    Returns:
        A :class:`Trajectory` whose ``waypoint_times`` are the times the
        waypoints are passed [s] (between ticks in general; the first is 0,
        the last the duration).

    Raises:
        ShapeError: ``waypoints`` not ``(K, J)`` with K >= 2 (``J`` the arm's
            joint count with an arm), or limits of the wrong shape.
        JointLimitError: a waypoint outside the arm's joint range.
        InvalidArgumentError: limits not > 0 (or missing without an arm, or
            a joint with neither a finite ``vmax`` nor a finite ``amax``), a
            bad period, a motion longer than the clock allows.
    """
    points = as_float_array(waypoints, "waypoints")
    if points.ndim != 2 or points.shape[0] < 2 or points.shape[1] < 1:
        raise ShapeError("waypoints", "shape (K, J) with K >= 2", f"shape {points.shape}")
    joints = points.shape[1]
    if arm is not None:
        if not isinstance(arm, Arm):
            raise InvalidArgumentError("arm", "an Arm or None", describe(arm))
        if joints != arm.n:
            raise ShapeError(
                "waypoints", f"shape (K, {arm.n}) for this arm", f"shape {points.shape}"
            )
        arm.require_within_limits(points, "waypoints")
        vmax = arm.velocity_limit if vmax is None else vmax
        amax = arm.acceleration_limit if amax is None else amax
        joint_names = joint_names or arm.joint_names
    if vmax is None or amax is None:
        name = "vmax" if vmax is None else "amax"
        raise InvalidArgumentError(name, "limits (or the arm=, whose limits are taken)", "None")
    v_lim = limits(vmax, "vmax", joints, infinite=True)
    a_lim = limits(amax, "amax", joints, infinite=True)
    unbounded = np.isinf(v_lim) & np.isinf(a_lim)
    if unbounded.any():  # the motion's time needs one finite rate limit per joint
        raise InvalidArgumentError(
            "vmax",
            "a finite vmax or amax for every joint (inf means no limit; pass vmax= or amax=)",
            f"both infinite for joint {int(np.argmax(unbounded))}",
        )
    j_lim = None if jmax is None else limits(jmax, "jmax", joints, infinite=True)
    if j_lim is not None and np.isinf(j_lim).all():
        j_lim = None
    period = as_float(period, "period", positive=True)
    steps = np.abs(np.diff(points, axis=0)).max(axis=1)
    keep = np.concatenate([[True], steps > _MERGE])
    knots = points[keep]
    if knots.shape[0] < 2:  # a standstill of one period
        still = points[[0, -1]]
        zero = np.zeros_like(still)
        return Trajectory(
            np.array([0.0, period]),
            still,
            zero,
            zero,
            joint_names=joint_names,
            waypoint_times=np.array([0.0, period]),
        )
    knots[-1] = points[-1]
    plan = _Plan(v_lim, a_lim, j_lim, period, joint_names)
    move = _smooth(knots, plan)
    if arm is None or knots.shape[0] == 2 or arm.within_limits(move.q).all():
        return move
    return _stop_at_each(knots, plan)


class _Plan(NamedTuple):
    """What every leg of a plan shares: the limits (inf: none), the clock, the names."""

    vmax: FloatArray
    amax: FloatArray
    jmax: FloatArray | None
    period: float
    joint_names: tuple[str, ...]


def _stop_at_each(knots: FloatArray, plan: _Plan) -> Trajectory:
    """Rest at every knot: straight time-optimal segments, joined on the clock."""
    pieces = [_smooth(knots[k : k + 2], plan) for k in range(knots.shape[0] - 1)]
    q = np.concatenate([pieces[0].q] + [p.q[1:] for p in pieces[1:]])
    dq = np.concatenate([pieces[0].dq] + [p.dq[1:] for p in pieces[1:]])
    ddq = np.concatenate([pieces[0].ddq] + [p.ddq[1:] for p in pieces[1:]])
    ends = np.cumsum([0] + [p.n_samples - 1 for p in pieces])  # each knot's sample
    return Trajectory(
        plan.period * np.arange(q.shape[0], dtype=np.float64),
        q,
        dq,
        ddq,
        joint_names=plan.joint_names,
        waypoint_times=plan.period * ends.astype(np.float64),
    )


def _smooth(knots: FloatArray, plan: _Plan) -> Trajectory:
    """Time-optimal along the clamped cubic spline through ``knots`` (K >= 2), in the core."""
    size = int(np.clip(_GRID_PER_SEGMENT * (knots.shape[0] - 1), _GRID_MIN, _GRID_MAX))
    # Limits so small that the motion cannot fit the clock are named before the kernel
    # runs: its scale of the time law underflows with them (vmax = 1e-300 found no plan).
    _fits_the_clock(knots, plan.vmax, plan.amax, plan.jmax, plan.period)
    status, q, dq, ddq, marks = via_plan(
        np.ascontiguousarray(knots),
        plan.vmax,
        plan.amax,
        plan.jmax,
        plan.period,
        size,
        float(MAX_CLOCK_SAMPLES),
    )
    if status == PLAN_OVERFLOW:
        raise InvalidArgumentError(
            "waypoints", "joint steps whose lengths fit in float64 [rad]", "overflowing steps"
        )
    if status == PLAN_TOO_LONG:  # name the limit (or the period) to blame
        _fits_the_clock(knots, plan.vmax, plan.amax, plan.jmax, plan.period)
        raise clock_overrun("more than the clock's samples")
    if status != PLAN_OK:
        raise InvalidArgumentError(
            "vmax",
            "limits that admit a motion along the path, within float64's range",
            f"none found with vmax = {plan.vmax.tolist()!r}, amax = {plan.amax.tolist()!r}",
        )
    t = plan.period * np.arange(q.shape[0], dtype=np.float64)
    return Trajectory(t, q, dq, ddq, joint_names=plan.joint_names, waypoint_times=marks)
