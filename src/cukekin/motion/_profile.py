"""Rest-to-rest one-joint profiles of a given duration, jerk-limited or not.

A joint at rest at ``p0`` moves to rest at ``pf`` with ``|v| <= V``,
``|a| <= A`` and ``|jerk| <= J``: a ramp up to a peak velocity, a cruise, the
mirror ramp down. :func:`rest_profile` lowers the peak velocity until the
move lasts a given duration (Ruckig's time synchronisation of the joints of a
move). ``J = inf`` gives the acceleration-limited (trapezoidal) profile. The
profile from a moving state (``cukekin.retarget``) is computed in the core
(src/core/motion/stop_profile.cpp).

A profile is a list of segments ``(duration, a_start, jerk)``: the
acceleration is set to ``a_start`` at the segment's start (a jump only when
J is infinite) and changes at ``jerk`` during it.
"""

from __future__ import annotations

import math

import numpy as np

from .._typing import FloatArray

__all__ = ["Profile", "advance", "rest_profile", "velocity_change"]

Segment = tuple[float, float, float]


def velocity_change(v: float, a: float, target: float, amax: float, jmax: float) -> list[Segment]:
    """The fastest change from ``(v, a)`` to ``(target, 0)``, ``|a| <= amax``, ``|j| <= jmax``."""
    infinite = math.isinf(jmax)
    v_stop = v if infinite else v + a * abs(a) / (2.0 * jmax)
    sign = 1.0 if target >= v_stop else -1.0
    a1, dv = sign * a, sign * (target - v)  # mirrored so that the acceleration rises first
    if infinite:
        return [(dv / amax, sign * amax, 0.0)] if dv > 0.0 else []
    peak_sq = jmax * dv + 0.5 * a1 * a1
    peak = math.sqrt(max(peak_sq, 0.0))
    hold = 0.0
    if peak > amax:
        peak = amax
        hold = max((dv - (2.0 * amax * amax - a1 * a1) / (2.0 * jmax)) / amax, 0.0)
    rise = max((peak - a1) / jmax, 0.0)
    fall = peak / jmax
    return [
        (rise, sign * a1, sign * jmax),
        (hold, sign * peak, 0.0),
        (fall, sign * peak, -sign * jmax),
    ]


def advance(p: float, v: float, a: float, segments: list[Segment]) -> tuple[float, float, float]:
    """The state after ``segments`` from ``(p, v, a)``."""
    for duration, a_start, jerk in segments:
        a = a_start
        t = duration
        p += v * t + a * t * t / 2.0 + jerk * t * t * t / 6.0
        v += a * t + jerk * t * t / 2.0
        a += jerk * t
    return p, v, a


class Profile:
    """A one-joint profile: its segments from an initial state, sampled in closed form.

    Args:
        p0: Start position [rad].
        v0: Start velocity [rad/s].
        a0: Start acceleration [rad/s^2].
        segments: ``(duration [s], a_start [rad/s^2], jerk [rad/s^3])``.
        goal: The position it ends at, at rest [rad] (set exactly at the end).
    """

    def __init__(self, p0: float, v0: float, a0: float, segments: list[Segment], goal: float):
        self.segments = [s for s in segments if s[0] > 0.0]
        self.goal = goal
        starts = [(p0, v0, a0)]
        for seg in self.segments:
            starts.append(advance(*starts[-1], [seg]))
        self._starts = starts
        self._times = np.concatenate([[0.0], np.cumsum([s[0] for s in self.segments])])
        self.duration = float(self._times[-1])

    def sample(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position, velocity and acceleration at times ``t`` [s] (at rest on ``goal`` after)."""
        p, v, a = (np.empty_like(t) for _ in range(3))
        done = t >= self.duration
        p[done], v[done], a[done] = self.goal, 0.0, 0.0
        if not self.segments:
            p[~done], v[~done], a[~done] = self._starts[0]
            return p, v, a
        index = np.clip(
            np.searchsorted(self._times, t, side="right") - 1, 0, len(self.segments) - 1
        )
        for k, (_, a_start, jerk) in enumerate(self.segments):
            pick = (index == k) & ~done
            if not pick.any():
                continue
            tau = t[pick] - self._times[k]
            p_k, v_k, _ = self._starts[k]
            p[pick] = p_k + v_k * tau + a_start * tau**2 / 2.0 + jerk * tau**3 / 6.0
            v[pick] = v_k + a_start * tau + jerk * tau**2 / 2.0
            a[pick] = a_start + jerk * tau
        return p, v, a


def _ramp_time(vp: float, amax: float, jmax: float) -> float:
    """Time of the fastest change from rest to ``(vp, 0)``, ``vp >= 0``."""
    if math.isinf(jmax):
        return vp / amax
    if vp >= amax * amax / jmax:
        return vp / amax + amax / jmax
    return 2.0 * math.sqrt(vp / jmax)


def _rest_duration(distance: float, vmax: float, amax: float, jmax: float) -> tuple[float, float]:
    """``(duration, peak velocity)`` of the fastest rest-to-rest move over ``distance >= 0``.

    The ramp up to ``vp`` and the one down from it are mirror images, so
    the distance without a cruise is ``vp * ramp_time(vp)``, increasing in
    ``vp``: solved in closed form per ramp shape; a cruise at ``vmax`` makes
    up what ``vmax`` leaves.
    """
    if distance <= 0.0:
        return 0.0, 0.0
    if vmax * _ramp_time(vmax, amax, jmax) <= distance:
        return _ramp_time(vmax, amax, jmax) + distance / vmax, vmax
    if math.isinf(jmax):
        vp = math.sqrt(amax * distance)
    else:
        vp = (0.5 * distance * math.sqrt(jmax)) ** (2.0 / 3.0)  # no acceleration plateau
        if vp >= amax * amax / jmax:  # a plateau: vp^2 / amax + vp amax / jmax = distance
            lead = amax / jmax
            vp = 0.5 * amax * (-lead + math.sqrt(lead * lead + 4.0 * distance / amax))
    return 2.0 * _ramp_time(vp, amax, jmax), vp


def rest_profile(
    p0: float, goal: float, duration: float, vmax: float, amax: float, jmax: float
) -> Profile:
    """A rest-to-rest profile lasting ``duration`` (if longer than the fastest): a lower cruise.

    The time of a rest-to-rest move falls as its velocity limit rises, so the
    limit that makes it last ``duration`` is found by bisection on the closed
    form (the joints of a move then start and stop together, Ruckig's time
    synchronisation).

    Args:
        p0: Start position [rad].
        goal: End position [rad].
        duration: The duration wanted [s]; one below the fastest move's
            (0, say) gives the fastest.
        vmax: Velocity limit [rad/s] > 0.
        amax: Acceleration limit [rad/s^2] > 0.
        jmax: Jerk limit [rad/s^3] > 0, or ``inf``.

    Returns:
        A :class:`Profile` from ``p0`` at rest to ``goal`` at rest.
    """
    distance = abs(goal - p0)
    sign = 1.0 if goal >= p0 else -1.0
    fastest, peak = _rest_duration(distance, vmax, amax, jmax)
    limit = vmax
    if fastest < duration and distance > 0.0:
        lo, hi = 0.0, vmax
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            if not lo < mid < hi:
                break
            if _rest_duration(distance, mid, amax, jmax)[0] > duration:
                lo = mid
            else:
                hi = mid
        limit = hi
        peak = _rest_duration(distance, limit, amax, jmax)[1]
    if distance == 0.0:
        return Profile(p0, 0.0, 0.0, [], goal)
    up = velocity_change(0.0, 0.0, sign * peak, amax, jmax)
    down = velocity_change(sign * peak, 0.0, 0.0, amax, jmax)
    ramps = 2.0 * _ramp_time(peak, amax, jmax)
    cruise = (distance - peak * ramps / 2.0) / peak if peak > 0.0 else 0.0
    middle = [(cruise, 0.0, 0.0)] if cruise > 0.0 else []
    return Profile(p0, 0.0, 0.0, up + middle + down, goal)
