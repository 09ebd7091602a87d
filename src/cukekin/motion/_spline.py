"""The clamped cubic spline through joint waypoints, parameterised by chord length.

``q(s)`` passes every waypoint at its knot ``s_k`` (the cumulative Euclidean
length of the joint steps), is C2, and has ``dq/ds = 0`` at both ends (the
path leaves and reaches them at rest). Through two waypoints it is the
straight line between them, parameterised uniformly. This is the path TOPP-RA's examples
time (``toppra.SplineInterpolator(s, waypoints, bc_type="clamped")``), so the
two time laws are compared on the same geometry.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray

__all__ = ["ClampedSpline"]


class ClampedSpline:
    """Clamped cubic spline through ``knots`` at the chord-length parameters.

    Args:
        knots: Joint waypoints [rad], shape ``(K, J)``, K >= 2, consecutive
            ones distinct.
    """

    def __init__(self, knots: FloatArray):
        self.knots = knots
        steps = np.linalg.norm(np.diff(knots, axis=0), axis=1)
        self.s = np.concatenate([[0.0], np.cumsum(steps)])
        h = steps
        count = knots.shape[0]
        system = np.zeros((count, count))
        rhs = np.zeros_like(knots)
        slope = np.diff(knots, axis=0) / h[:, None]
        system[0, 0], system[0, 1] = 2.0 * h[0], h[0]
        rhs[0] = 6.0 * slope[0]
        system[-1, -2], system[-1, -1] = h[-1], 2.0 * h[-1]
        rhs[-1] = -6.0 * slope[-1]
        for i in range(1, count - 1):
            system[i, i - 1], system[i, i], system[i, i + 1] = (
                h[i - 1],
                2.0 * (h[i - 1] + h[i]),
                h[i],
            )
            rhs[i] = 6.0 * (slope[i] - slope[i - 1])
        self.h = h
        # Two waypoints: the straight line, parameterised uniformly (the clamped cubic is
        # the same line with dq/ds = 0 at its ends, which only slows the grid down there).
        self.linear = count == 2
        self.m = np.zeros_like(knots) if self.linear else np.linalg.solve(system, rhs)

    @property
    def length(self) -> float:
        """The path parameter at the last waypoint."""
        return float(self.s[-1])

    def grid(self, points: int) -> FloatArray:
        """About ``points`` parameters, the knots among them, spaced evenly per segment."""
        per = np.maximum(4, np.ceil(points * self.h / self.length).astype(np.int64))
        parts = [np.linspace(self.s[k], self.s[k + 1], int(n) + 1)[:-1] for k, n in enumerate(per)]
        return np.concatenate([*parts, [self.s[-1]]])

    def evaluate(self, s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``q``, ``dq/ds``, ``d2q/ds2``, ``d3q/ds3`` at ``s``, each ``(len(s), J)``."""
        k = np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, self.h.size - 1)
        h = self.h[k][:, None]
        b = ((s - self.s[k]) / self.h[k])[:, None]
        a = 1.0 - b
        y0, y1 = self.knots[k], self.knots[k + 1]
        m0, m1 = self.m[k], self.m[k + 1]
        q = a * y0 + b * y1 + ((a**3 - a) * m0 + (b**3 - b) * m1) * h * h / 6.0
        q_s = (
            (y1 - y0) / h - (3.0 * a * a - 1.0) / 6.0 * h * m0 + (3.0 * b * b - 1.0) / 6.0 * h * m1
        )
        if self.linear:
            zero = np.zeros_like(q)
            return q, np.broadcast_to((y1 - y0) / h, q.shape).copy(), zero, zero
        q_ss = a * m0 + b * m1
        q_sss = np.broadcast_to((m1 - m0) / h, q.shape)
        return q, q_s, q_ss, q_sss
