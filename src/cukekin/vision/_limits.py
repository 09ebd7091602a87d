"""Each servo command clamped to the joint, velocity and acceleration limits, and a safe stop.

A command is the next set-point on the controller clock. Of the joint rate a
servo asks for, the set-point takes: the whole vector scaled into ``vmax``
(its direction kept); the change from the last rate scaled into
``amax * period`` (likewise); then, per joint, no more speed towards a
limit than lets it stop before the limit at ``amax``::

    |dq| <= -amax h + sqrt((amax h)^2 + 2 amax d)      (d: distance left, h: period)

(the discrete stopping distance ``dq h + dq^2 / (2 amax)`` fits in ``d``), never
braking harder than ``amax`` either. So every set-point lies within the joint
limits, every step within ``vmax * h`` and every second difference within
``amax * h^2``: what the CAN streamer checks before it sends a frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._errors import InvalidArgumentError, NonFiniteError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, describe, frozen_copy
from ..model import Arm

__all__ = ["BRAKING", "SAFETY", "RateLimits"]

BRAKING = 0.7
"""Fraction of the stopping speed ``sqrt(2 amax d)`` a servo's rate may reach (margin for lag)."""

SAFETY = 0.999
"""Fraction of each limit a command uses (the rest absorbs float rounding and the
DBC's 0.01 deg quantisation of the wire value)."""


def _per_joint(value: ArrayLike | None, default: FloatArray, name: str, n: int) -> FloatArray:
    words = f"a finite limit > 0 or {n} of them"
    array = np.asarray(default if value is None else as_float_array(value, name, expected=words))
    if array.shape == ():
        array = np.full(n, float(array))
    if array.shape != (n,) or not (np.isfinite(array) & (array > 0)).all():
        hint = " (an Arm from a URDF has no acceleration limit: give amax)" if value is None else ""
        raise InvalidArgumentError(
            name, words + hint, describe(value if value is not None else default)
        )
    result: FloatArray = frozen_copy(array)
    return result


@dataclass(frozen=True, eq=False)
class RateLimits:
    """Joint limits a servo's commands keep, on a clock period.

    Attributes:
        arm: The arm (its position limits and joint names).
        vmax: Velocity limits [rad/s], ``(n,)``.
        amax: Acceleration limits [rad/s^2], ``(n,)``.
        period: The clock period [s].
    """

    arm: Arm
    vmax: FloatArray
    amax: FloatArray
    period: float

    @classmethod
    def of(
        cls, arm: Arm, period: float, vmax: ArrayLike | None = None, amax: ArrayLike | None = None
    ) -> RateLimits:
        """The arm's limits (or tighter ones given), on ``period``.

        Args:
            arm: The arm.
            period: The clock period [s] > 0.
            vmax: Velocity limits [rad/s], a scalar or ``(n,)``; the arm's if None.
            amax: Acceleration limits [rad/s^2]; the arm's if None (must be finite).
        """
        if not isinstance(arm, Arm):
            raise InvalidArgumentError("arm", "an Arm", describe(arm))
        if arm.n != arm.nv:
            raise InvalidArgumentError(
                "arm", "an arm whose joints are all revolute or prismatic (nq == nv)", describe(arm)
            )
        n = arm.n
        return cls(
            arm,
            _per_joint(vmax, arm.velocity_limit, "vmax", n),
            _per_joint(amax, arm.acceleration_limit, "amax", n),
            as_float(period, "period", positive=True, maximum=1.0, unit="s"),
        )

    def check_start(self, q: FloatArray, name: str = "q_start") -> None:
        """Refuse a start outside the joint limits (a servo never drives from there)."""
        self.arm.require_within_limits(q, name)

    def braking(self, wanted: FloatArray, gain: float) -> FloatArray:
        """A servo's rate scaled so that it can still stop where its error ends (no overshoot).

        A proportional servo asks for ``gain * d`` with ``d`` the joint distance
        left; from ``|dq| > sqrt(2 amax |d|)`` the joints could not stop in
        time at ``amax``, overshoot and reverse through their dead band (which
        then hunts). The whole rate is scaled (its direction kept) so that each
        joint's ``|dq| <= BRAKING * sqrt(2 amax |d|)``, ``d = dq / gain``.

        Args:
            wanted: The servo's rate [rad/s], ``(n,)``.
            gain: Its gain [1/s] > 0.
        """
        rate = np.abs(np.where(np.isfinite(wanted), wanted, 0.0))
        cap = BRAKING * np.sqrt(2.0 * self.amax * rate / gain)
        scale = min(1.0, float(np.min(np.where(rate > cap, cap / np.maximum(rate, 1e-300), 1.0))))
        out: FloatArray = wanted * scale
        return out

    def next_setpoint(
        self, q: FloatArray, dq: FloatArray, wanted: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """The next set-point and its rate, from the last ones and the rate a servo asks for.

        Args:
            q: The last set-point [rad], ``(n,)``, within the limits.
            dq: The last set-point's rate [rad/s], ``(n,)`` (its step over the period).
            wanted: The rate asked for [rad/s], ``(n,)`` (non-finite: treated as a stop).

        Returns:
            ``(q_next, dq_next)``.
        """
        n = self.arm.n
        if np.shape(q) != (n,) or np.shape(dq) != (n,) or np.shape(wanted) != (n,):
            raise ShapeError(
                "q",
                f"q, dq and wanted of shape ({n},)",
                f"{np.shape(q)}, {np.shape(dq)}, {np.shape(wanted)}",
            )
        if not (np.isfinite(q).all() and np.isfinite(dq).all()):
            raise NonFiniteError("q", "a finite last set-point and rate", f"{q!r}, {dq!r}")
        h = self.period
        vmax, amax = SAFETY * self.vmax, SAFETY * self.amax
        v = np.where(np.isfinite(wanted), wanted, 0.0)
        v = v * min(1.0, float(np.min(vmax / np.maximum(np.abs(v), 1e-300))))
        change = v - dq
        v = dq + change * min(1.0, float(np.min(amax * h / np.maximum(np.abs(change), 1e-300))))
        ah = amax * h
        lower, upper = self.arm.lower, self.arm.upper
        room_up = np.maximum(upper - q, 0.0)
        room_down = np.maximum(q - lower, 0.0)
        brake_up = -ah + np.sqrt(ah * ah + 2.0 * amax * room_up)
        brake_down = -ah + np.sqrt(ah * ah + 2.0 * amax * room_down)
        up = np.maximum(brake_up, dq - ah)
        down = np.maximum(brake_down, -dq - ah)
        v = np.clip(v, -down, up)
        q_next = np.clip(q + v * h, lower, upper)
        return q_next, (q_next - q) / h

    def stop_ramp(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """Set-points that bring the joints from ``(q, dq)`` to rest within the limits, ``(M, n)``.

        Each joint slows by at most ``amax * period`` per period; ``M = 0`` when at rest.

        Args:
            q: The last set-point [rad], ``(n,)``.
            dq: Its rate [rad/s], ``(n,)``.
        """
        h, ah = self.period, SAFETY * self.amax * self.period
        rows = []
        v, here = np.array(dq, np.float64), np.array(q, np.float64)
        while np.any(v != 0.0):
            v = np.sign(v) * np.maximum(np.abs(v) - ah, 0.0)
            here = np.clip(here + v * h, self.arm.lower, self.arm.upper)
            rows.append(here.copy())
        return np.array(rows, dtype=np.float64).reshape(-1, len(q))
