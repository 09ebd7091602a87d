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

from .._core.motion import PLAN_OK, stop_profiles
from .._errors import InvalidArgumentError, PlanningFailed, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_int, describe
from ..collision import CollisionChecker, plan_path
from ._clock import CAN_PERIOD, MAX_CLOCK_SAMPLES, clock_overrun
from ._profile import Profile, advance, velocity_change
from ._trajectory import Trajectory
from ._via import limits, via_moves

__all__ = ["retarget", "sample_profiles"]

_FAR = 1e6  # [rad] a step this long is the position's fault, not the limits'
# A limit this many times what a one-tick motion of the state needs cannot slow the motion
# below one tick: it is lowered to that (an infinite one too), where the kernel is exact.
_HEADROOM = 1e4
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


def _working_limits(
    q: FloatArray,
    v0: FloatArray,
    a0: FloatArray,
    goal: FloatArray,
    limits_in: tuple[FloatArray, FloatArray, FloatArray],
    period: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The limits the kernel works with: each capped at ``_HEADROOM`` times a one-tick scale.

    A motion of the state to rest at the goal within one period needs a velocity of about
    ``S_v = |goal - q| / h + |dq| + |ddq| h``, an acceleration of ``S_a = S_v / h + |ddq|``
    and a jerk of ``S_a / h``. A limit far above its scale can only let the motion end
    sooner within the first period, where the samples are the state and the goal at rest
    either way: capping it keeps the samples and keeps the kernel's arithmetic (its scan of
    the peak velocity over ``[-vmax, vmax]``, cubes of durations) far from overflow and
    cancellation. An infinite limit (none) is capped the same way. Capped limits are lower
    than the given ones, so the motion keeps those too.
    """
    v_lim, a_lim, j_lim = limits_in
    h = period
    with np.errstate(over="ignore", invalid="ignore"):
        s_v = np.abs(goal - q) / h + np.abs(v0) + np.abs(a0) * h
        s_a = s_v / h + np.abs(a0)
        scales = (s_v, s_a, 2.0 * s_a / h)
        out = []
        for limit, scale in zip((v_lim, a_lim, j_lim), scales, strict=True):
            # A joint at rest on its goal (scale 0) stays there under any limit: 1 will do.
            cap = np.where(scale > 0.0, _HEADROOM * scale, 1.0)
            working = np.minimum(limit, np.where(np.isfinite(cap), cap, np.inf))
            out.append(working)
    return out[0], out[1], out[2]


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
    checker: CollisionChecker | None = None,
    timeout: float = 1.0,
    seed: int = 0,
) -> Trajectory:
    """From a moving state to rest at ``q_goal``, jerk-limited and time-optimal per joint.

    With a ``checker``, the move is collision-free: the direct profile when
    the checker finds it free (between samples too); else every joint brakes
    on its jerk-limited stop (the same kernel, to where the joints come to
    rest: the fastest way to rest), and from there :func:`cukekin.plan_path`
    plans a path around the scene to ``q_goal``, timed by
    :func:`cukekin.via_moves` within the same limits (jerk included) and
    checked again. See docs/motions.md for an example.

    Args:
        q: Joint angles now [rad], shape ``(J,)``.
        dq: Joint velocities now [rad/s], shape ``(J,)``, within ``vmax``.
        ddq: Joint accelerations now [rad/s^2], shape ``(J,)``, within ``amax``.
        q_goal: The new goal [rad], shape ``(J,)``, reached at rest.
        vmax: Velocity limits [rad/s] > 0, a scalar or ``(J,)``; ``inf``
            for none.
        amax: Acceleration limits [rad/s^2] > 0, a scalar or ``(J,)``;
            ``inf`` for none.
        jmax: Jerk limits [rad/s^3] > 0, a scalar or ``(J,)``; ``inf`` for
            none (the acceleration then steps between samples).
        period: Clock period [s].
        joint_names: Names for the trajectory's joints (the checker's arm's
            by default when a checker is given).
        checker: A :class:`cukekin.CollisionChecker` of the arm that moves,
            or None for no collision check.
        timeout: Planning time limit [s] of the detour (with a checker).
        seed: Seed of the planner (the same seed, the same detour).

    Returns:
        A :class:`Trajectory` on the clock whose first sample is ``(q, dq,
        ddq)`` and whose last is ``q_goal`` at rest (a detour: its
        ``waypoint_times`` are the stop and the planned waypoints); ``|dq| <= vmax``,
        ``|ddq| <= amax`` and ``|diff(ddq)| / period <= jmax`` at every sample.

    Raises:
        ShapeError: a state or goal of the wrong shape, limits of the wrong
            shape.
        InvalidArgumentError: limits not > 1e-300 (NaN too); a state past
            ``vmax`` or ``amax``, or one from which the velocity limit cannot
            be kept (``|dq + ddq |ddq| / (2 jmax)| > vmax``: the joint is
            still accelerating too hard); a bad period; a checker of
            another joint count.
        PlanningFailed: with a checker, the stop itself collides (no time
            to go round: the message names the pair), the stop or the goal
            leaves the arm's joint range, or no free detour was found.
    """
    if checker is not None:
        if not isinstance(checker, CollisionChecker):
            raise InvalidArgumentError("checker", "a CollisionChecker or None", describe(checker))
        joint_names = joint_names or checker.arm.joint_names
    move = _retarget(q, dq, ddq, q_goal, vmax, amax, jmax, period, joint_names)
    if checker is None:
        return move
    if move.n_joints != checker.arm.n:
        raise InvalidArgumentError(
            "checker", f"a CollisionChecker of an arm of {move.n_joints} joints", repr(checker)
        )
    timeout = as_float(timeout, "timeout", positive=True)
    seed = as_int(seed, "seed", minimum=0)
    if checker.check(move).ok:
        return move
    return _detour(move, (vmax, amax, jmax), period, joint_names, checker, timeout, seed)


def _stop_point(
    q: FloatArray, v0: FloatArray, a0: FloatArray, a_lim: FloatArray, j_lim: FloatArray
) -> FloatArray:
    """Where each joint comes to rest on its fastest jerk-limited braking (``(J,)`` [rad])."""
    out = np.empty_like(q)
    for k in range(q.shape[0]):
        segments = velocity_change(
            float(v0[k]), float(a0[k]), 0.0, float(a_lim[k]), float(j_lim[k])
        )
        out[k] = advance(float(q[k]), float(v0[k]), float(a0[k]), segments)[0]
    return out


def _detour(
    direct: Trajectory,
    limits_in: tuple[ArrayLike, ArrayLike, ArrayLike],
    period: float,
    joint_names: tuple[str, ...],
    checker: CollisionChecker,
    timeout: float,
    seed: int,
) -> Trajectory:
    """Brake to rest, then a planned, timed and checked path to the goal."""
    arm = checker.arm
    q0, v0, a0 = direct.q[0], direct.dq[0], direct.ddq[0]
    goal = direct.q[-1]
    joints = q0.shape[0]
    v_lim = limits(limits_in[0], "vmax", joints, infinite=True)
    a_lim = limits(limits_in[1], "amax", joints, infinite=True)
    j_lim = limits(limits_in[2], "jmax", joints, infinite=True)
    with np.errstate(over="ignore", invalid="ignore"):
        rest = _stop_point(q0, v0, a0, a_lim, j_lim)
    stop = _retarget(q0, v0, a0, rest, *limits_in, period, joint_names)
    report = checker.check(stop)
    if not report.ok:
        raise PlanningFailed(
            f"retarget: the direct move collides, and so does the stop before a detour "
            f"(t = {report.time or 0.0:.3f} s): no time to go round",
            report.pair,
        )
    rest = stop.q[-1]
    for name, where in (("the stop", rest), ("q_goal", goal)):
        if not arm.within_limits(where):
            raise PlanningFailed(f"retarget: {name} leaves the arm's joint range: no detour")
    path = plan_path(checker, rest, goal, timeout=timeout, seed=seed)
    j_via = None if np.isinf(j_lim).all() else j_lim
    tail = via_moves(path, arm=arm, vmax=v_lim, amax=a_lim, jmax=j_via, period=period)
    if not checker.check(tail).ok:  # the smooth motion left the proven segments: rest at each
        pieces = [
            via_moves(path[k : k + 2], arm=arm, vmax=v_lim, amax=a_lim, jmax=j_via, period=period)
            for k in range(path.shape[0] - 1)
        ]
        tail = _joined(pieces, period, joint_names)
    whole = _joined([stop, tail], period, joint_names)
    report = checker.check(whole)
    if not report.ok:  # pragma: no cover - every piece was checked
        raise PlanningFailed("retarget: the detour collides", report.pair)
    return whole


def _joined(pieces: list[Trajectory], period: float, joint_names: tuple[str, ...]) -> Trajectory:
    """Pieces at rest end to start, on one clock; the joins are the waypoints."""
    q = np.concatenate([pieces[0].q] + [p.q[1:] for p in pieces[1:]])
    dq = np.concatenate([pieces[0].dq] + [p.dq[1:] for p in pieces[1:]])
    ddq = np.concatenate([pieces[0].ddq] + [p.ddq[1:] for p in pieces[1:]])
    ends = np.cumsum([0] + [p.n_samples - 1 for p in pieces])
    return Trajectory(
        period * np.arange(q.shape[0], dtype=np.float64),
        q,
        dq,
        ddq,
        joint_names=joint_names,
        waypoint_times=period * ends.astype(np.float64),
    )


def _retarget(
    q: ArrayLike,
    dq: ArrayLike,
    ddq: ArrayLike,
    q_goal: ArrayLike,
    vmax: ArrayLike,
    amax: ArrayLike,
    jmax: ArrayLike,
    period: float,
    joint_names: tuple[str, ...],
) -> Trajectory:
    """The direct move (see :func:`retarget`)."""
    q0 = _vector(q, "q", None)
    joints = q0.shape[0]
    v0, a0 = _vector(dq, "dq", joints), _vector(ddq, "ddq", joints)
    goal = _vector(q_goal, "q_goal", joints)
    v_lim = limits(vmax, "vmax", joints, infinite=True)
    a_lim = limits(amax, "amax", joints, infinite=True)
    j_lim = limits(jmax, "jmax", joints, infinite=True)
    period = as_float(period, "period", positive=True)
    slack = 1.0 + _STATE_TOLERANCE
    with np.errstate(over="ignore"):
        if not np.isfinite(goal - q0).all():  # 1e308 to -1e308: no step can be told
            raise InvalidArgumentError(
                "q_goal", "a goal whose distance from q fits in float64 [rad]", repr(goal.tolist())
            )
    with np.errstate(over="ignore", invalid="ignore"):  # near float64's range: inf compares right
        _check_state(v0, a0, v_lim, a_lim, j_lim, slack)
        v_work, a_work, j_work = _working_limits(q0, v0, a0, goal, (v_lim, a_lim, j_lim), period)
        # Where the jerk limit allows any step of the acceleration between two samples, the
        # acceleration-limited profile is the fastest, and it keeps the sampled jerk within it.
        j_eff = np.where(j_work * period >= 2.0 * a_work, np.inf, j_work)
        # Nor does a higher acceleration limit than a velocity change of 2 vmax can reach matter.
        a_eff = np.minimum(a_work, np.abs(a0) + 2.0 * np.sqrt(j_work * v_work))
    status, q_out, dq_out, ddq_out = stop_profiles(
        q0, v0, a0, goal, v_work, a_eff, j_eff, period, float(MAX_CLOCK_SAMPLES)
    )
    if status != PLAN_OK:  # too long for the clock: name what to blame
        _fits_the_clock(q0, goal, v_lim, a_lim, j_lim, period)
        raise clock_overrun("a motion longer than the clock's samples")
    _require_within(q_out, dq_out, ddq_out, (v_lim, a_lim, j_lim), period)
    t = period * np.arange(q_out.shape[0], dtype=np.float64)
    return Trajectory(
        t,
        q_out,
        dq_out,
        ddq_out,
        joint_names=joint_names,
        waypoint_times=np.array([0.0, t[-1]]),
    )


def _require_within(
    q: FloatArray,
    dq: FloatArray,
    ddq: FloatArray,
    limits_in: tuple[FloatArray, FloatArray, FloatArray],
    period: float,
) -> None:
    """The last guard before a motion goes out: its samples keep the limits, or it is refused.

    The kernel's profiles keep them by construction; this catches what float64 cannot
    represent (a state or goal near its range), so nothing past a limit reaches the arm.
    """
    v_lim, a_lim, j_lim = limits_in
    slack = 1.0 + 1e-6
    with np.errstate(over="ignore", invalid="ignore"):
        steps = (
            (np.abs(np.diff(q, axis=0)) / period, v_lim, "vmax"),
            (np.abs(dq), v_lim, "vmax"),
            (np.abs(np.diff(dq, axis=0)) / period, a_lim, "amax"),
            (np.abs(ddq), a_lim, "amax"),
            (np.abs(np.diff(ddq, axis=0)) / period, j_lim, "jmax"),
        )
        for rate, limit, name in steps:
            if not (np.isfinite(q).all() and (rate <= limit * slack + 1e-300).all()):
                raise InvalidArgumentError(
                    name,
                    "limits and a state whose motion float64 can sample within them",
                    f"{name} = {limit.tolist()!r} (check the units of q, q_goal and the limits)",
                )
