"""Joint motion through via-points without stopping: C2 quintic Hermite segments.

Method: between waypoints k and k+1 (duration T_k) each joint follows the
quintic Hermite polynomial with the waypoints' positions, knot velocities v_k
and zero knot accelerations. Zero accelerations at the knots make ddq
continuous (it is 0 there) and the motion C2; the knot velocities make dq
continuous. A joint keeps moving through a waypoint when it goes on in the
same direction (v_k the harmonic mean of the neighbouring slopes, which never
overshoots the waypoints, so a waypoint at a joint limit is never passed) and
stops there when it turns back (v_k = 0, as the paper's cycle does for every
joint). The ends are at rest (v = 0, a = 0), like the cycloid's.

Why not a global cubic spline: it has non-zero acceleration at the ends (a
jump from rest), overshoots between waypoints (past joint limits), and one
waypoint moves every segment. The quintic segments are local, exact at the
waypoints, and their peaks are cheap to evaluate.

Each T_k is fitted to the limits (a few multiplicative updates from the
rest-to-rest quintic's durations), then rounded up to whole clock periods so
every waypoint falls on a tick, and the samples are checked.
"""

from __future__ import annotations

import math

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array
from ._clock import CAN_PERIOD, MAX_CLOCK_SAMPLES, whole_ticks
from ._trajectory import Trajectory

__all__ = ["via_moves"]

_GRID = np.linspace(0.0, 1.0, 257)  # per-segment grid on which the peaks are found
_REST_V = 1.875  # peak velocity of the rest-to-rest quintic, x |delta| / T
_REST_A = 10.0 / math.sqrt(3.0)  # its peak acceleration, x |delta| / T^2


def _basis(u: FloatArray) -> tuple[FloatArray, ...]:
    """H5, H1, H4 (position at 1, velocity at 0, velocity at 1) and their u-derivatives."""
    u2, u3 = u * u, u * u * u
    u4, u5 = u3 * u, u3 * u2
    h5 = 10 * u3 - 15 * u4 + 6 * u5
    h1 = u - 6 * u3 + 8 * u4 - 3 * u5
    h4 = -4 * u3 + 7 * u4 - 3 * u5
    d5, d1, d4 = (
        30 * u2 - 60 * u3 + 30 * u4,
        1 - 18 * u2 + 32 * u3 - 15 * u4,
        -12 * u2 + 28 * u3 - 15 * u4,
    )
    e5, e1, e4 = (
        60 * u - 180 * u2 + 120 * u3,
        -36 * u + 96 * u2 - 60 * u3,
        -24 * u + 84 * u2 - 60 * u3,
    )
    return h5, h1, h4, d5, d1, d4, e5, e1, e4


_GRID_BASIS = _basis(_GRID)


def _knot_velocities(delta: FloatArray, durations: FloatArray) -> FloatArray:
    """(K, J): 0 at the ends and where a joint turns back, else the harmonic mean of slopes."""
    slopes = delta / durations[:, None]
    before, after = slopes[:-1], slopes[1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = np.where(before * after > 0.0, 2.0 * before * after / (before + after), 0.0)
    zero = np.zeros((1, delta.shape[1]))
    return np.concatenate([zero, mean, zero])


def _ratios(
    delta: FloatArray, durations: FloatArray, vmax: FloatArray, amax: FloatArray
) -> FloatArray:
    """Per segment: the factor its duration needs to meet the limits on the grid (<= 1: met)."""
    v = _knot_velocities(delta, durations)
    _, _, _, d5, d1, d4, e5, e1, e4 = _GRID_BASIS
    big_t = durations[:, None, None]
    with np.errstate(over="ignore"):  # a huge T: T^2 = inf, the term 0 as it should be
        dq = (
            (delta[:, None] * d5[:, None]) / big_t
            + v[:-1, None] * d1[:, None]
            + v[1:, None] * d4[:, None]
        )
        ddq = (delta[:, None] * e5[:, None]) / big_t**2 + (
            v[:-1, None] * e1[:, None] + v[1:, None] * e4[:, None]
        ) / big_t
    rv = (np.abs(dq) / vmax).max(axis=(1, 2))
    ra = (np.abs(ddq) / amax).max(axis=(1, 2))
    return np.asarray(np.maximum(rv, np.sqrt(ra)))


def _limits(value: ArrayLike, name: str, joints: int) -> FloatArray:
    array = as_float_array(value, name)
    if array.ndim > 1 or (array.ndim == 1 and array.shape[0] != joints):
        raise ShapeError(name, f"a scalar or shape ({joints},)", f"shape {array.shape}")
    if not (array >= 1e-300).all():
        raise InvalidArgumentError(name, "limits > 1e-300 and finite", repr(array.tolist()))
    return np.broadcast_to(array, (joints,)).copy()


def via_moves(
    waypoints: ArrayLike,
    *,
    vmax: ArrayLike,
    amax: ArrayLike,
    period: float = CAN_PERIOD,
    joint_names: tuple[str, ...] = (),
) -> Trajectory:
    """Joint motion through ``waypoints``, at rest only at the first and the last.

    Piecewise quintic Hermite (see the module's docstring for the method and
    why): q passes every waypoint exactly, on a clock tick; dq and ddq are
    continuous and within the limits at every sample.

    Args:
        waypoints: Joint angles [rad], shape ``(K, J)``, K >= 2. Consecutive
            equal waypoints are merged.
        vmax: Joint velocity limits [rad/s] > 0, a scalar or ``(J,)``.
        amax: Joint acceleration limits [rad/s^2] > 0, a scalar or ``(J,)``.
        period: Clock period [s].
        joint_names: Names for the trajectory's joints (default
            ``joint1`` .. ``jointJ``).

    Returns:
        A :class:`Trajectory` whose ``waypoint_times`` are the times the
        waypoints are passed.

    Raises:
        ShapeError: ``waypoints`` not ``(K, J)`` with K >= 2, or limits of
            the wrong shape.
        InvalidArgumentError: limits not > 0 and finite, a bad period, a
            motion longer than the clock allows.
    """
    points = as_float_array(waypoints, "waypoints")
    if points.ndim != 2 or points.shape[0] < 2 or points.shape[1] < 1:
        raise ShapeError("waypoints", "shape (K, J) with K >= 2", f"shape {points.shape}")
    joints = points.shape[1]
    v_lim, a_lim = _limits(vmax, "vmax", joints), _limits(amax, "amax", joints)
    period = as_float(period, "period", positive=True)
    keep = np.concatenate([[True], np.any(np.diff(points, axis=0) != 0.0, axis=1)])
    knots = points[keep]
    if knots.shape[0] < 2:
        knots = np.vstack([knots, knots])
    delta = np.diff(knots, axis=0)
    with np.errstate(over="ignore"):
        rest = np.maximum(
            _REST_V * np.abs(delta) / v_lim, np.sqrt(_REST_A * np.abs(delta) / a_lim)
        ).max(axis=1)
    if not (rest.sum() < MAX_CLOCK_SAMPLES * period):
        raise InvalidArgumentError(
            "vmax",
            f"vmax and amax that allow the motion within {MAX_CLOCK_SAMPLES} periods "
            f"of {period!r} s",
            f"a motion of at least {float(rest.sum())!r} s",
        )
    durations = np.maximum(rest, period)
    for _ in range(40):  # fit: each segment scaled towards its limit
        durations = np.maximum(durations * _ratios(delta, durations, v_lim, a_lim) ** 0.7, period)
    ticks = np.maximum(1, whole_ticks(durations, period)).astype(np.int64)
    for _ in range(1000):
        ratio = _ratios(delta, np.asarray(ticks * period, dtype=np.float64), v_lim, a_lim)
        if (ratio <= 1.0).all():
            break
        grow = whole_ticks(ticks * np.maximum(ratio, 1.0), 1.0).astype(np.int64)
        ticks = np.where(ratio > 1.0, np.maximum(grow, ticks + 1), ticks)
    else:  # pragma: no cover - the limits are met after a few rounds
        raise InvalidArgumentError("vmax", "limits the motion can be timed for", "none found")
    return _sample(knots, delta, ticks, period, joint_names)


def _sample(
    knots: FloatArray,
    delta: FloatArray,
    ticks: np.ndarray,
    period: float,
    joint_names: tuple[str, ...],
) -> Trajectory:
    """Evaluate the segments on the clock; waypoints exactly on their ticks."""
    if int(ticks.sum()) >= MAX_CLOCK_SAMPLES:
        raise InvalidArgumentError(
            "vmax",
            f"a motion of at most {MAX_CLOCK_SAMPLES} periods",
            f"{int(ticks.sum())} periods",
        )
    if not math.isfinite(float(ticks.sum()) * period):
        raise InvalidArgumentError(
            "period", "a period whose clock times are finite [s]", repr(period)
        )
    durations = ticks * period
    v = _knot_velocities(delta, durations)
    starts = np.concatenate([[0], np.cumsum(ticks)])
    total = int(starts[-1])
    t = np.arange(total + 1, dtype=np.float64) * period
    segment = np.minimum(
        np.searchsorted(starts, np.arange(total + 1), side="right") - 1, len(ticks) - 1
    )
    local = (np.arange(total + 1) - starts[segment]) / ticks[segment]
    h5, h1, h4, d5, d1, d4, e5, e1, e4 = _basis(local)
    big_t = durations[segment][:, None]
    d, v0, v1 = delta[segment], v[segment], v[segment + 1]
    q = knots[segment] + d * h5[:, None] + big_t * (v0 * h1[:, None] + v1 * h4[:, None])
    dq = d * d5[:, None] / big_t + v0 * d1[:, None] + v1 * d4[:, None]
    with np.errstate(over="ignore"):  # a huge T: T^2 = inf, the term 0 as it should be
        ddq = d * e5[:, None] / big_t**2 + (v0 * e1[:, None] + v1 * e4[:, None]) / big_t
    q[starts] = knots  # every waypoint exactly, on its tick
    dq[starts] = v
    ddq[starts] = 0.0
    return Trajectory(
        t, q, dq, ddq, joint_names=joint_names, waypoint_times=starts.astype(np.float64) * period
    )
