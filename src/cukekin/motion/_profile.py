"""Time-optimal one-joint profiles to a goal at rest, jerk-limited or not.

A joint starts in any state ``(p0, v0, a0)`` within its limits and must end at
rest at ``pf`` with ``|v| <= V``, ``|a| <= A`` and ``|jerk| <= J`` on the way.
The profile has three phases:

1. the fastest velocity change from ``(v0, a0)`` to a peak velocity ``vp``
   with the acceleration back to 0 (jerk +-J to an acceleration peak of at
   most A, hold, jerk back);
2. a cruise at ``vp`` (only when ``|vp| = V``);
3. the fastest stop from ``(vp, 0)`` to rest.

Every ``vp`` in ``[-V, V]`` at which the distance covered equals
``pf - p0`` is found (a scan, then bisection; the distance is not monotonic
in ``vp`` near the velocity reached by just ending the acceleration), and
the fastest wins; if even ``V`` (or ``-V``) falls short, the cruise makes up
the rest. A stop whose acceleration never crosses 0 (the joint brakes all
the way, the velocity falls monotonically) has no peak velocity: that
family is searched by the acceleration it rises to before braking. Where
the acceleration crosses 0 the velocity is extreme, and each side of that
extreme is a time-optimal velocity change; the fastest of all candidates is
Ruckig's step 1 (checked against Ruckig in the tests). ``J = inf`` gives
the acceleration-limited (trapezoidal) profile.

A profile is a list of segments ``(duration, a_start, jerk)``: the
acceleration is set to ``a_start`` at the segment's start (a jump only when
J is infinite) and changes at ``jerk`` during it.
"""

from __future__ import annotations

import math

import numpy as np

from .._typing import FloatArray

__all__ = ["Profile", "stop_profile"]

Segment = tuple[float, float, float]
_SCAN = 33  # peak velocities tried in [-vmax, vmax] before the bisections


def _velocity_change(v: float, a: float, target: float, amax: float, jmax: float) -> list[Segment]:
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


def _advance(p: float, v: float, a: float, segments: list[Segment]) -> tuple[float, float, float]:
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
            starts.append(_advance(*starts[-1], [seg]))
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


def _plan(
    v0: float, a0: float, vp: float, vmax: float, amax: float, jmax: float, cruise: float
) -> list[Segment]:
    first = _velocity_change(v0, a0, vp, amax, jmax)
    last = _velocity_change(vp, 0.0, 0.0, amax, jmax)
    middle = [(cruise, 0.0, 0.0)] if cruise > 0.0 else []
    return first + middle + last


def _braking(v0: float, a0: float, a_up: float, amax: float, jmax: float) -> list[Segment] | None:
    """A stop whose acceleration never reaches 0 before the end (v falls monotonically).

    The acceleration rises from ``a0`` to ``a_up <= 0``, falls to ``a_down``
    (held at ``-amax`` if it gets there) and rises to 0 as v reaches 0.
    """
    down_sq = jmax * v0 + a_up * a_up - 0.5 * a0 * a0
    if down_sq < a_up * a_up:
        return None
    a_down, hold = -math.sqrt(down_sq), 0.0
    if a_down < -amax:
        a_down = -amax
        hold = (v0 + (2.0 * a_up * a_up - a0 * a0 - 2.0 * amax * amax) / (2.0 * jmax)) / amax
        if hold < 0.0:
            return None
    return [
        ((a_up - a0) / jmax, a0, jmax),
        ((a_up - a_down) / jmax, a_up, -jmax),
        (hold, -amax, 0.0),
        (-a_down / jmax, a_down, jmax),
    ]


def _braking_candidates(
    v0: float, a0: float, distance: float, amax: float, jmax: float
) -> list[list[Segment]]:
    """Every braking stop (see :func:`_braking`) that covers ``distance``, either direction."""
    out: list[list[Segment]] = []
    for sign in (1.0, -1.0):
        v, a, d = sign * v0, sign * a0, sign * distance
        if not (a < 0.0 and v > 0.0):
            continue

        def miss(a_up: float, v: float = v, a: float = a, d: float = d) -> float | None:
            plan = _braking(v, a, a_up, amax, jmax)
            return None if plan is None else _advance(0.0, v, a, plan)[0] - d

        grid = np.linspace(a, 0.0, _SCAN).tolist()
        values = [miss(x) for x in grid]
        for k in range(len(grid) - 1):
            f_lo, f_hi = values[k], values[k + 1]
            if f_lo is None or f_hi is None or (f_lo < 0.0) == (f_hi < 0.0):
                continue
            lo, hi = grid[k], grid[k + 1]
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                f_mid = miss(mid) if lo < mid < hi else None
                if f_mid is None:
                    break
                if (f_mid < 0.0) == (f_lo < 0.0):
                    lo = mid
                else:
                    hi = mid
            plan = _braking(v, a, 0.5 * (lo + hi), amax, jmax)
            if plan is not None:
                out.append([(t, sign * a_start, sign * j) for t, a_start, j in plan])
    return out


def _lands(v0: float, a0: float, distance: float, segments: list[Segment]) -> bool:
    """Whether ``segments`` are finite, non-negative and end at rest on ``distance``."""
    if not all(math.isfinite(t) and t >= 0.0 for t, _, _ in segments):
        return False
    p, v, _ = _advance(0.0, v0, a0, segments)
    scale = abs(distance) + abs(v0) * sum(t for t, _, _ in segments) + 1e-300
    return abs(p - distance) <= 1e-6 * scale and abs(v) <= 1e-6 * (abs(v0) + 1.0)


def stop_profile(
    p0: float, v0: float, a0: float, goal: float, vmax: float, amax: float, jmax: float
) -> Profile:
    """The time-optimal profile from ``(p0, v0, a0)`` to rest at ``goal``.

    The caller checks that the state is within the limits and that the
    velocity limit can be kept from it (``|v0 + a0 |a0| / (2 jmax)| <= vmax``).

    Args:
        p0: Start position [rad].
        v0: Start velocity [rad/s].
        a0: Start acceleration [rad/s^2].
        goal: End position, at rest [rad].
        vmax: Velocity limit [rad/s] > 0.
        amax: Acceleration limit [rad/s^2] > 0.
        jmax: Jerk limit [rad/s^3] > 0, or ``inf`` for none.

    Returns:
        The :class:`Profile`.
    """
    distance = goal - p0

    def reach(vp: float) -> float:
        return _advance(0.0, v0, a0, _plan(v0, a0, vp, vmax, amax, jmax, 0.0))[0] - distance

    candidates: list[list[Segment]] = []
    high, low = reach(vmax), reach(-vmax)
    if high <= 0.0:
        candidates.append(_plan(v0, a0, vmax, vmax, amax, jmax, -high / vmax))
    if low >= 0.0:
        candidates.append(_plan(v0, a0, -vmax, vmax, amax, jmax, low / vmax))
    # The distance is not monotonic in vp near the velocity the joint reaches by just
    # ending its acceleration: every crossing is a profile, the fastest one wins.
    v_stop = v0 if math.isinf(jmax) else v0 + a0 * abs(a0) / (2.0 * jmax)
    grid = sorted({*np.linspace(-vmax, vmax, _SCAN).tolist(), min(max(v_stop, -vmax), vmax)})
    values = [reach(v) for v in grid]
    for k in range(len(grid) - 1):
        lo, hi, f_lo = grid[k], grid[k + 1], values[k]
        if f_lo == 0.0:
            candidates.append(_plan(v0, a0, lo, vmax, amax, jmax, 0.0))
            continue
        if (f_lo < 0.0) == (values[k + 1] < 0.0):
            continue
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if not lo < mid < hi:
                break
            if (reach(mid) < 0.0) == (f_lo < 0.0):
                lo = mid
            else:
                hi = mid
        candidates.append(_plan(v0, a0, 0.5 * (lo + hi), vmax, amax, jmax, 0.0))
    if not math.isinf(jmax):
        candidates += _braking_candidates(v0, a0, distance, amax, jmax)
    if not candidates:  # pragma: no cover - reach(-vmax) <= 0 <= reach(vmax) has a crossing
        candidates.append(_plan(v0, a0, 0.0, vmax, amax, jmax, 0.0))
    valid = [c for c in candidates if _lands(v0, a0, distance, c)]
    segments = min(valid or candidates, key=lambda c: sum(seg[0] for seg in c))
    return Profile(p0, v0, a0, segments, goal)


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
    up = _velocity_change(0.0, 0.0, sign * peak, amax, jmax)
    down = _velocity_change(sign * peak, 0.0, 0.0, amax, jmax)
    ramps = 2.0 * _ramp_time(peak, amax, jmax)
    cruise = (distance - peak * ramps / 2.0) / peak if peak > 0.0 else 0.0
    middle = [(cruise, 0.0, 0.0)] if cruise > 0.0 else []
    return Profile(p0, 0.0, 0.0, up + middle + down, goal)
