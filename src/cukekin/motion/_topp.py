"""The time-optimal time law along a path, and fitting it to the controller clock.

:func:`parameterise` calls the compiled reachability kernel (the TOPP-RA idea,
src/core/motion/topp.cpp): on a grid of the path parameter ``s`` it returns
the largest ``x = (ds/dt)^2`` that keeps every joint within its velocity and
acceleration limits and still stops at the end. Between grid points ``d2s/dt2``
is constant, so ``s(t)`` is piecewise quadratic and known in closed form
(:class:`PathLaw`).

A jerk limit is met by smoothing: ``s(t)`` is averaged over a moving window of
width ``w`` (a box filter), which makes ``d2s/dt2`` continuous and
``d3s/dt3`` bounded, and lengthens the motion by ``w``. The window is chosen
among a few multiples of ``amax / jmax`` for the shortest result.

Then :func:`fastest` samples the law on the clock and slows it uniformly (time
scaled by ``k``: velocities by ``1/k``, accelerations by ``1/k^2``, jerks by
``1/k^3``) until every sample, and every finite difference of the samples, is
within the limits, with the last sample on a tick.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from .._errors import InvalidArgumentError
from .._kin_core import TOPP_OK, topp
from .._typing import FloatArray
from ._clock import MAX_CLOCK_SAMPLES

__all__ = ["PathLaw", "clock_overrun", "fastest", "parameterise"]

# (q, dq, ddq, jerk or None) of the path's joints at (s, ds/dt, d2s/dt2, d3s/dt3)
Joints = Callable[
    [FloatArray, FloatArray, FloatArray, FloatArray],
    tuple[FloatArray, FloatArray, FloatArray, FloatArray | None],
]

_WINDOWS = (0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0)  # x max(amax / jmax) [s]


class PathLaw:
    """``s(t)`` from the TOPP nodes, an optional smoothing window and a time scale.

    Args:
        s: Path parameter at the grid points, shape ``(N,)``, increasing.
        x: ``(ds/dt)^2`` there, shape ``(N,)``, >= 0, 0 at both ends.
        window: Width of the smoothing window [s], >= 0.
        scale: Time scale >= 1 (the law runs ``scale`` times slower).
    """

    def __init__(self, s: FloatArray, x: FloatArray, window: float = 0.0, scale: float = 1.0):
        self.s, self.x, self.window, self.scale = s, x, window, scale
        sd = np.sqrt(np.maximum(x, 0.0))
        ds = np.diff(s)
        with np.errstate(divide="ignore"):
            dt = 2.0 * ds / (sd[:-1] + sd[1:])
        self.sd = sd
        self.u = (x[1:] - x[:-1]) / (2.0 * ds)
        self.t_nodes = np.concatenate([[0.0], np.cumsum(dt)])
        area = s[:-1] * dt + sd[:-1] * dt**2 / 2.0 + self.u * dt**3 / 6.0
        self.area = np.concatenate([[0.0], np.cumsum(area)])  # integral of s(t) dt

    @property
    def finite(self) -> bool:
        """Whether the law reaches the end in finite time."""
        return bool(np.isfinite(self.t_nodes[-1]))

    @property
    def base(self) -> float:
        """Duration before scaling [s]: the TOPP time plus the window."""
        return float(self.t_nodes[-1]) + self.window

    @property
    def duration(self) -> float:
        """Duration [s]."""
        return self.scale * self.base

    def scaled(self, scale: float) -> PathLaw:
        """The same law at another time scale."""
        law = object.__new__(PathLaw)
        law.__dict__.update(self.__dict__)
        law.scale = scale
        return law

    def smoothed(self, window: float) -> PathLaw:
        """The same TOPP nodes with another smoothing window (scale 1)."""
        law = self.scaled(1.0)
        law.window = window
        return law

    def _raw(self, t: FloatArray) -> tuple[FloatArray, ...]:
        """s, ds/dt, d2s/dt2 and the integral of s at unscaled, unsmoothed times."""
        end = float(self.t_nodes[-1])
        index = np.clip(np.searchsorted(self.t_nodes, t, side="right") - 1, 0, self.s.size - 2)
        tau = np.clip(t, 0.0, end) - self.t_nodes[index]
        s0, v0, u = self.s[index], self.sd[index], self.u[index]
        s = s0 + v0 * tau + u * tau**2 / 2.0
        sd = v0 + u * tau
        sdd = np.where((t >= 0.0) & (t < end), u, 0.0)
        area = self.area[index] + s0 * tau + v0 * tau**2 / 2.0 + u * tau**3 / 6.0
        area = np.where(t < 0.0, self.s[0] * t, area)
        area = np.where(t > end, self.area[-1] + self.s[-1] * (t - end), area)
        s = np.where(t >= end, self.s[-1], np.where(t <= 0.0, self.s[0], s))
        sd = np.where((t >= end) | (t <= 0.0), 0.0, sd)
        return s, np.maximum(sd, 0.0), sdd, area

    def evaluate(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(s, ds/dt, d2s/dt2, d3s/dt3)`` at times ``t`` [s] from the start."""
        k = np.float64(self.scale)  # powers of a huge scale overflow to inf (rates 0), never raise
        tt = np.asarray(t, dtype=np.float64) / k
        w = self.window
        if w == 0.0:
            s, sd, sdd, _ = self._raw(tt)
            with np.errstate(over="ignore"):
                return s, sd / k, sdd / k**2, np.zeros_like(s)
        s1, sd1, sdd1, area1 = self._raw(tt)
        s0, sd0, sdd0, area0 = self._raw(tt - w)
        s = np.clip((area1 - area0) / w, self.s[0], self.s[-1])
        s = np.where(tt >= self.base, self.s[-1], s)
        with np.errstate(over="ignore"):
            return s, (s1 - s0) / w / k, (sd1 - sd0) / w / k**2, (sdd1 - sdd0) / w / k**3


def parameterise(
    s: FloatArray, q_s: FloatArray, q_ss: FloatArray, vmax: FloatArray, amax: FloatArray
) -> PathLaw:
    """The time-optimal law on the grid ``s`` (at rest at both ends).

    Args:
        s: Path parameter grid, shape ``(N,)``, increasing.
        q_s: ``dq/ds`` there, shape ``(N, J)``.
        q_ss: ``d2q/ds2`` there, shape ``(N, J)``.
        vmax: Velocity limits [rad/s], shape ``(J,)``.
        amax: Acceleration limits [rad/s^2], shape ``(J,)``.

    Raises:
        InvalidArgumentError: the limits admit no motion along the path (a
            point where a joint would need an unbounded rate).
    """
    x = np.empty(s.size)
    status = topp(
        np.ascontiguousarray(s),
        np.ascontiguousarray(q_s),
        np.ascontiguousarray(q_ss),
        vmax,
        amax,
        0.0,
        0.0,
        x,
    )
    law = PathLaw(s, x) if status == TOPP_OK else None
    if law is None or not law.finite:
        raise InvalidArgumentError(
            "vmax", "limits that admit a motion along the path", "none (a joint's rate unbounded)"
        )
    return law


def _ratio(
    q: FloatArray,
    dq: FloatArray,
    ddq: FloatArray,
    jerk: FloatArray | None,
    period: float,
    vmax: FloatArray,
    amax: FloatArray,
    jmax: FloatArray | None,
) -> float:
    """The time scale the samples still need: 1 or less when every limit is met."""
    rv = max(
        float((np.abs(dq) / vmax).max()), float((np.abs(np.diff(q, axis=0)) / period / vmax).max())
    )
    ra = max(
        float((np.abs(ddq) / amax).max()),
        float((np.abs(np.diff(dq, axis=0)) / period / amax).max()),
    )
    need = max(rv, math.sqrt(ra))
    if jmax is not None:
        rj = float((np.abs(np.diff(ddq, axis=0)) / period / jmax).max())
        if jerk is not None:
            rj = max(rj, float((np.abs(jerk) / jmax).max()))
        need = max(need, rj ** (1.0 / 3.0))
    return need


class _Bounds(NamedTuple):
    """The clock period [s] and the limits a fit meets (``jmax`` None: no jerk limit)."""

    period: float
    vmax: FloatArray
    amax: FloatArray
    jmax: FloatArray | None


def clock_overrun(got: str) -> InvalidArgumentError:
    """The error of a motion longer than the clock allows (``got``: what it would take)."""
    return InvalidArgumentError(
        "vmax", f"limits that allow the motion within {MAX_CLOCK_SAMPLES} periods", got
    )


def _fit(
    law: PathLaw, joints: Joints, bounds: _Bounds
) -> tuple[PathLaw, FloatArray, tuple[FloatArray, FloatArray, FloatArray]]:
    """Scale ``law`` until its clock samples meet the limits; the last sample on a tick.

    Returns:
        ``(law, t, (q, dq, ddq))``: the scaled law, the sample times and the
        joints there.

    Raises:
        InvalidArgumentError: the motion is longer than the clock allows.
    """
    period = bounds.period
    scale = max(law.scale, 1.0)
    for _ in range(30):
        span = scale * law.base / period
        if not span < MAX_CLOCK_SAMPLES:
            raise clock_overrun(f"{span!r} periods")
        ticks = max(1, math.ceil(span - 1e-9))
        law = law.scaled(ticks * period / law.base)
        t = np.arange(ticks + 1, dtype=np.float64) * period
        q, dq, ddq, jerk = joints(*law.evaluate(t))
        need = _ratio(q, dq, ddq, jerk, *bounds)
        if need <= 1.0:
            return law, t, (q, dq, ddq)
        scale = law.scale * need * (1.0 + 1e-9)
    raise InvalidArgumentError("vmax", "limits the motion can be timed for", "none found")


def fastest(
    law: PathLaw,
    joints: Joints,
    period: float,
    vmax: FloatArray,
    amax: FloatArray,
    jmax: FloatArray | None,
) -> tuple[PathLaw, FloatArray, tuple[FloatArray, FloatArray, FloatArray]]:
    """The law scaled until its clock samples meet the limits, the last sample on a tick.

    Without a jerk limit that is all; with one, the shortest of a few
    smoothing windows: multiples of the time the jerk limit needs to build up
    the acceleration the unsmoothed law reaches (never below a period: the
    jerk is measured between samples); no smoothing is tried too.

    Returns:
        ``(law, t, (q, dq, ddq))``: the scaled law, the sample times and the
        joints there.

    Raises:
        InvalidArgumentError: the motion is longer than the clock allows.
    """
    plain = _fit(law, joints, _Bounds(period, vmax, amax, None))
    if jmax is None:
        return plain
    peak = np.abs(plain[2][2]).max(axis=0)
    unit = float((peak / jmax).max())
    bounds = _Bounds(period, vmax, amax, jmax)
    best = _fit(law, joints, bounds)
    for factor in _WINDOWS[1:]:
        window = max(factor * unit, period)
        trial = _fit(law.smoothed(window), joints, bounds)
        if trial[0].duration < best[0].duration:
            best = trial
    return best
