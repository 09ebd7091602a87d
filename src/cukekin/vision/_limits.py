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

__all__ = ["BRAKING", "MAX_STOP_CYCLES", "SAFETY", "RateLimits"]

BRAKING = 0.7
"""Fraction of the stopping speed ``sqrt(2 amax d)`` a servo's rate may reach (margin for lag)."""

SAFETY = 0.999
"""Fraction of each limit a command uses (the rest absorbs float rounding; the
streamer checks the set-points before it rounds them to the DBC's 0.01 deg)."""

MAX_STOP_CYCLES = 100_000
"""Most clock periods a stop from ``vmax`` at ``amax`` may take (1000 s on the 10 ms
clock): slower limits are refused, so a stop ramp is always a bounded array."""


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
        vmax: Velocity limits [rad/s], ``(n,)`` (a scalar: every joint's; None: the arm's).
        amax: Acceleration limits [rad/s^2], ``(n,)`` (likewise).
        period: The clock period [s], 0 to 1.

    Raises:
        InvalidArgumentError: a limit not finite and > 0, or limits so slow that a
            stop from ``vmax`` takes more than :data:`MAX_STOP_CYCLES` periods.
    """

    arm: Arm
    vmax: FloatArray
    amax: FloatArray
    period: float

    def __post_init__(self) -> None:
        if not isinstance(self.arm, Arm):
            raise InvalidArgumentError("arm", "an Arm", describe(self.arm))
        if self.arm.n != self.arm.nv:
            raise InvalidArgumentError(
                "arm",
                "an arm whose joints are all revolute or prismatic (nq == nv)",
                describe(self.arm),
            )
        n = self.arm.n
        period = as_float(self.period, "period", positive=True, maximum=1.0, unit="s")
        vmax = _per_joint(self.vmax, self.arm.velocity_limit, "vmax", n)
        amax = _per_joint(self.amax, self.arm.acceleration_limit, "amax", n)
        cycles = float(np.max(vmax / (amax * period)))
        if not cycles <= MAX_STOP_CYCLES:
            raise InvalidArgumentError(
                "amax",
                f"limits that stop from vmax within MAX_STOP_CYCLES = {MAX_STOP_CYCLES} "
                "periods (amax >= vmax / (period * MAX_STOP_CYCLES))",
                f"a stop of {cycles:.3g} periods",
            )
        object.__setattr__(self, "period", period)
        object.__setattr__(self, "vmax", vmax)
        object.__setattr__(self, "amax", amax)

    def _state(self, q: ArrayLike, dq: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """``q`` and ``dq`` as float arrays ``(n,)``: finite, within the limits and ``vmax``."""
        n = self.arm.n
        angles = as_float_array(q, "q")
        rate = as_float_array(dq, "dq")
        if angles.shape != (n,) or rate.shape != (n,):
            raise ShapeError(
                "q", f"q and dq of shape ({n},)", f"{np.shape(angles)}, {np.shape(rate)}"
            )
        angles = self.arm.require_within_limits(angles, "q")
        if not (np.abs(rate) <= self.vmax * (1.0 + 1e-6)).all():
            j = int(np.argmax(np.abs(rate) / self.vmax))
            raise InvalidArgumentError(
                "dq",
                "a last rate within vmax [rad/s] (the last set-point's step)",
                f"{rate[j]:g} rad/s at joint {j} (vmax {self.vmax[j]:g})",
            )
        return angles, np.array(rate, dtype=np.float64)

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
        return cls(arm, vmax, amax, period)  # type: ignore[arg-type]  # None: the arm's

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
        self, q: ArrayLike, dq: ArrayLike, wanted: ArrayLike
    ) -> tuple[FloatArray, FloatArray]:
        """The next set-point and its rate, from the last ones and the rate a servo asks for.

        Args:
            q: The last set-point [rad], ``(n,)``, within the limits.
            dq: The last set-point's rate [rad/s], ``(n,)`` (its step over the period).
            wanted: The rate asked for [rad/s], ``(n,)`` (non-finite: treated as a stop).

        Returns:
            ``(q_next, dq_next)``.

        Raises:
            ShapeError, NonFiniteError: not finite values of shape ``(n,)``.
            JointLimitError: ``q`` outside the joint limits.
            InvalidArgumentError: ``dq`` beyond ``vmax``.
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
        here, rate = self._state(q, dq)
        request = as_float_array(wanted, "wanted", finite=False)
        h = self.period
        vmax, amax = SAFETY * self.vmax, SAFETY * self.amax
        v = np.where(np.isfinite(request), request, 0.0)
        v = v * min(1.0, float(np.min(vmax / np.maximum(np.abs(v), 1e-300))))
        change = v - rate
        v = rate + change * min(1.0, float(np.min(amax * h / np.maximum(np.abs(change), 1e-300))))
        ah = amax * h
        lower, upper = self.arm.lower, self.arm.upper
        room_up = np.maximum(upper - here, 0.0)
        room_down = np.maximum(here - lower, 0.0)
        brake_up = -ah + np.sqrt(ah * ah + 2.0 * amax * room_up)
        brake_down = -ah + np.sqrt(ah * ah + 2.0 * amax * room_down)
        up = np.maximum(brake_up, rate - ah)
        down = np.maximum(brake_down, -rate - ah)
        v = np.clip(v, -down, up)
        q_next = np.clip(here + v * h, lower, upper)
        return q_next, (q_next - here) / h

    def stop_ramp(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """Set-points that bring the joints from ``(q, dq)`` to rest within the limits, ``(M, n)``.

        Each joint slows by at most ``amax * period`` per period; ``M = 0`` when at rest.

        Args:
            q: The last set-point [rad], ``(n,)``, within the joint limits.
            dq: Its rate [rad/s], ``(n,)``, within ``vmax``.

        Raises:
            ShapeError, NonFiniteError: not finite values of shape ``(n,)``.
            JointLimitError: ``q`` outside the joint limits.
            InvalidArgumentError: ``dq`` beyond ``vmax``.
        """
        here, v = self._state(q, dq)
        h, ah = self.period, SAFETY * self.amax * self.period
        rows = []
        while np.any(v != 0.0):
            v = np.sign(v) * np.maximum(np.abs(v) - ah, 0.0)
            here = np.clip(here + v * h, self.arm.lower, self.arm.upper)
            rows.append(here.copy())
        return np.array(rows, dtype=np.float64).reshape(-1, self.arm.n)
