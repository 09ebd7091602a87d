"""Retargeting from a moving state: every joint on its time-optimal jerk-limited stop.

The fruit swung and the camera saw it again: the arm is moving (``q``,
``dq``, ``ddq``) and must come to rest at a new goal. The slowest joint
follows its time-optimal jerk-limited profile to the goal (what Ruckig computes
for one degree of freedom); every other joint is timed to arrive with it (the
same phases with a lower cruise: Ruckig's time synchronisation), or, where no
such profile exists, takes its own fastest and rests on the goal. The kernel
is compiled (src/core/motion/stop_profile.cpp).
The motion is sampled on the controller clock; its first sample is the given
state and its last the goal at rest, on the tick at or after the slowest
joint's arrival.
"""

from __future__ import annotations

import math

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._motion_core import PLAN_OK, stop_profiles
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array
from ._clock import CAN_PERIOD, MAX_CLOCK_SAMPLES, clock_overrun
from ._profile import Profile
from ._trajectory import Trajectory
from ._via import limits

__all__ = ["retarget", "sample_profiles"]

_FAR = 1e6  # [rad] a step this long is the position's fault, not the limits'
_STATE_TOLERANCE = 1e-9  # relative: a state this far past a limit is taken as on it


def _vector(value: ArrayLike, name: str, joints: int | None) -> FloatArray:
    array = as_float_array(value, name)
    if array.ndim != 1 or (joints is not None and array.shape[0] != joints):
        expected = "shape (J,)" if joints is None else f"shape ({joints},)"
        raise ShapeError(name, expected, f"shape {array.shape}")
    return np.array(array)


def sample_profiles(
    profiles: list[Profile],
    goal: FloatArray,
    period: float,
    joint_names: tuple[str, ...],
    at_least: float = 0.0,
    start: tuple[FloatArray, FloatArray, FloatArray] | None = None,
) -> Trajectory:
    """Sample per-joint profiles on the clock until the slowest is at rest on ``goal``.

    The motion lasts at least ``at_least`` [s] (a hold at the goal after).
    """
    longest = max(max(p.duration for p in profiles), at_least)
    span = longest / period
    if not span < MAX_CLOCK_SAMPLES:
        raise clock_overrun(f"{span!r} periods")
    ticks = max(1, math.ceil(span - 1e-12))
    t = np.arange(ticks + 1, dtype=np.float64) * period
    columns = [p.sample(t) for p in profiles]
    q, dq, ddq = (np.stack([c[i] for c in columns], axis=-1) for i in range(3))
    if start is not None:  # exactly the given state (an unlimited jerk jumps ddq at once)
        q[0], dq[0], ddq[0] = start
    q[-1], dq[-1], ddq[-1] = goal, 0.0, 0.0
    return Trajectory(t, q, dq, ddq, joint_names=joint_names, waypoint_times=np.array([0.0, t[-1]]))


def _fits_the_clock(
    q: FloatArray,
    goal: FloatArray,
    vmax: FloatArray,
    amax: FloatArray,
    jmax: FloatArray,
    period: float,
) -> None:
    """Refuse a motion the clock cannot hold, naming what to blame (lower bounds of its time)."""
    with np.errstate(over="ignore", invalid="ignore"):
        reach = np.abs(goal - q)
        bounds = {
            "vmax": float((reach / vmax).max()),
            "amax": float(np.sqrt(reach / amax).max()),
            "jmax": float(np.cbrt(reach / jmax).max()),
        }
    longest = max(bounds.values())
    if longest < MAX_CLOCK_SAMPLES * period:
        return
    if not float(reach.max()) < _FAR:
        name = "q" if float(np.abs(q).max()) >= float(np.abs(goal).max()) else "q_goal"
    elif longest >= MAX_CLOCK_SAMPLES * CAN_PERIOD:
        name = max(bounds, key=lambda k: bounds[k])
    else:
        name = "period"
    raise InvalidArgumentError(
        name,
        f"a motion of at most {MAX_CLOCK_SAMPLES} periods of {period!r} s",
        f"one of at least {longest!r} s",
    )


def _check_state(
    v0: FloatArray,
    a0: FloatArray,
    v_lim: FloatArray,
    a_lim: FloatArray,
    j_lim: FloatArray,
    slack: float,
) -> None:
    """Refuse a state past vmax or amax, or one from which vmax cannot be kept."""
    if (np.abs(v0) > v_lim * slack).any():
        raise InvalidArgumentError("dq", f"|dq| <= vmax = {v_lim.tolist()!r}", repr(v0.tolist()))
    if (np.abs(a0) > a_lim * slack).any():
        raise InvalidArgumentError("ddq", f"|ddq| <= amax = {a_lim.tolist()!r}", repr(a0.tolist()))
    v_stop = v0 + a0 * np.abs(a0) / (2.0 * j_lim)
    if (np.abs(v_stop) > v_lim * slack).any():
        raise InvalidArgumentError(
            "ddq",
            "a state from which vmax can be kept: |dq + ddq |ddq| / (2 jmax)| <= vmax",
            repr(a0.tolist()),
        )


def retarget(
    q: ArrayLike,
    dq: ArrayLike,
    ddq: ArrayLike,
    q_goal: ArrayLike,
    *,
    vmax: ArrayLike,
    amax: ArrayLike,
    jmax: ArrayLike,
    period: float = CAN_PERIOD,
    joint_names: tuple[str, ...] = (),
) -> Trajectory:
    """From a moving state to rest at ``q_goal``, jerk-limited and time-optimal per joint.

    Args:
        q: Joint angles now [rad], shape ``(J,)``.
        dq: Joint velocities now [rad/s], shape ``(J,)``, within ``vmax``.
        ddq: Joint accelerations now [rad/s^2], shape ``(J,)``, within ``amax``.
        q_goal: The new goal [rad], shape ``(J,)``, reached at rest.
        vmax: Velocity limits [rad/s] > 0, a scalar or ``(J,)``.
        amax: Acceleration limits [rad/s^2] > 0, a scalar or ``(J,)``.
        jmax: Jerk limits [rad/s^3] > 0, a scalar or ``(J,)``.
        period: Clock period [s].
        joint_names: Names for the trajectory's joints.

    Returns:
        A :class:`Trajectory` on the clock whose first sample is ``(q, dq,
        ddq)`` and whose last is ``q_goal`` at rest; ``|dq| <= vmax``,
        ``|ddq| <= amax`` and ``|diff(ddq)| / period <= jmax`` at every sample.

    Raises:
        ShapeError: a state or goal of the wrong shape, limits of the wrong
            shape.
        InvalidArgumentError: limits not > 0 and finite; a state past
            ``vmax`` or ``amax``, or one from which the velocity limit cannot
            be kept (``|dq + ddq |ddq| / (2 jmax)| > vmax``: the joint is
            still accelerating too hard); a bad period.
    """
    q0 = _vector(q, "q", None)
    joints = q0.shape[0]
    v0, a0 = _vector(dq, "dq", joints), _vector(ddq, "ddq", joints)
    goal = _vector(q_goal, "q_goal", joints)
    v_lim, a_lim = limits(vmax, "vmax", joints), limits(amax, "amax", joints)
    j_lim = limits(jmax, "jmax", joints)
    period = as_float(period, "period", positive=True)
    slack = 1.0 + _STATE_TOLERANCE
    with np.errstate(over="ignore"):  # limits near float64's range: inf compares right
        _check_state(v0, a0, v_lim, a_lim, j_lim, slack)
        # Where the jerk limit allows any step of the acceleration between two samples, the
        # acceleration-limited profile is the fastest, and it keeps the sampled jerk within it.
        j_eff = np.where(j_lim * period >= 2.0 * a_lim, np.inf, j_lim)
        # Nor does a higher acceleration limit than a velocity change of 2 vmax can reach matter.
        a_eff = np.minimum(a_lim, np.abs(a0) + 2.0 * np.sqrt(j_lim * v_lim))
    status, q_out, dq_out, ddq_out = stop_profiles(
        q0, v0, a0, goal, v_lim, a_eff, j_eff, period, float(MAX_CLOCK_SAMPLES)
    )
    if status != PLAN_OK:  # too long for the clock: name what to blame
        _fits_the_clock(q0, goal, v_lim, a_lim, j_lim, period)
        raise clock_overrun("a motion longer than the clock's samples")
    t = period * np.arange(q_out.shape[0], dtype=np.float64)
    return Trajectory(
        t,
        q_out,
        dq_out,
        ddq_out,
        joint_names=joint_names,
        waypoint_times=np.array([0.0, t[-1]]),
    )
