"""The harvest cycle: waypoints at rest joined by cycloidal segments."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import FloatArray
from .._validate import as_float, as_float_array, describe
from ..cucumber import DEFAULT_AMAX, DEFAULT_VMAX, CucumberArm
from ._clock import CAN_PERIOD, MAX_CLOCK_SAMPLES
from ._cycloid import cycloidal, min_duration
from ._trajectory import Trajectory

__all__ = ["DEFAULT_AMAX", "DEFAULT_VMAX", "HarvestCycle", "Waypoint", "plan_cycle"]


@dataclass(frozen=True)
class Waypoint:
    """A rest point of a cycle: joint angles, or a tool position to solve by IK.

    Attributes:
        name: A label ("home", "pre-grasp", ...).
        q: Joint angles [rad], 4 values; or None.
        position: Tool position in the base frame [m], 3 values; or None.
        pitch: Wrist constraint theta2 + theta3 + theta4 [rad] for ``position``.
        duration: Duration of the segment that arrives here [s] > 0; None to
            use the shortest one within the limits.
    """

    name: str
    q: tuple[float, ...] | None = None
    position: tuple[float, ...] | None = None
    pitch: float = 0.0
    duration: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidArgumentError("name", "a non-empty string", describe(self.name))
        if (self.q is None) == (self.position is None):
            raise InvalidArgumentError(
                "q", "exactly one of q and position", f"waypoint {self.name!r}"
            )
        if self.q is not None:
            q = as_float_array(self.q, "q", last=4)
            if q.shape != (4,):
                raise InvalidArgumentError("q", "4 joint angles [rad]", f"shape {q.shape}")
            object.__setattr__(self, "q", tuple(float(v) for v in q))
        if self.position is not None:
            p = as_float_array(self.position, "position", last=3)
            if p.shape != (3,):
                raise InvalidArgumentError("position", "3 coordinates [m]", f"shape {p.shape}")
            object.__setattr__(self, "position", tuple(float(v) for v in p))
        object.__setattr__(self, "pitch", as_float(self.pitch, "pitch"))
        if self.duration is not None:
            object.__setattr__(self, "duration", as_float(self.duration, "duration", positive=True))


@dataclass(frozen=True, eq=False)
class HarvestCycle:
    """A planned cycle.

    Attributes:
        trajectory: The whole cycle on the controller clock, ``q`` of shape
            ``(N, 4)``.
        names: Waypoint names, in order.
        q_waypoints: Joint angles at the waypoints [rad], shape ``(K, 4)``.
        arrival_times: When each waypoint is reached [s], shape ``(K,)``
            (0 for the first).
        period: The clock period [s].
    """

    trajectory: Trajectory
    names: tuple[str, ...]
    q_waypoints: FloatArray = field(repr=False)
    arrival_times: FloatArray
    period: float

    @property
    def duration(self) -> float:
        """Length of the cycle [s]."""
        return float(self.arrival_times[-1])

    def sample_index(self, name: str) -> int:
        """Index of the sample at which waypoint ``name`` is reached."""
        if name not in self.names:
            raise InvalidArgumentError("name", f"one of {list(self.names)}", repr(name))
        return round(float(self.arrival_times[self.names.index(name)]) / self.period)


def _resolve(arm: CucumberArm, waypoints: Sequence[Waypoint]) -> FloatArray:
    """Joint angles of every waypoint; IK seeded by the previous waypoint."""
    out = np.empty((len(waypoints), 4))
    previous: FloatArray | None = None
    for k, wp in enumerate(waypoints):
        if wp.q is not None:
            q = arm.require_within_limits(np.array(wp.q), "q")
        else:
            q = np.array(
                arm.ik(np.array(wp.position), pitch=wp.pitch, q_near=previous, strict=True).q
            )
        out[k] = q
        previous = q
    return out


def plan_cycle(
    arm: CucumberArm,
    waypoints: Sequence[Waypoint],
    *,
    vmax: Any = DEFAULT_VMAX,
    amax: Any = DEFAULT_AMAX,
    period: float = CAN_PERIOD,
) -> HarvestCycle:
    """Plan a cycle through ``waypoints``, at rest at each.

    Each segment is a cycloid, as long as the waypoint's ``duration`` or the
    shortest one within ``vmax`` and ``amax`` (:func:`min_duration`), rounded
    up to whole clock periods so every waypoint falls on a tick. A waypoint
    equal to the previous one holds for its duration (one period by default).

    Args:
        arm: The cucumber arm (its IK solves Cartesian waypoints).
        waypoints: Two or more waypoints; the first is the start.
        vmax: Joint velocity limits [rad/s], scalar or ``(4,)``.
        amax: Joint acceleration limits [rad/s^2], scalar or ``(4,)``.
        period: Clock period [s] (10 ms, the CAN period, by default).

    Returns:
        A :class:`HarvestCycle`.

    Raises:
        UnreachableTarget: a Cartesian waypoint cannot be reached.
        JointLimitError: a joint waypoint is outside the limits.
        InvalidArgumentError: fewer than two waypoints, bad limits or period.
    """
    if not isinstance(arm, CucumberArm):
        raise InvalidArgumentError("arm", "a CucumberArm", describe(arm))
    waypoints = tuple(waypoints)
    if len(waypoints) < 2 or not all(isinstance(w, Waypoint) for w in waypoints):
        raise InvalidArgumentError("waypoints", "two or more Waypoint", describe(waypoints))
    period = as_float(period, "period", positive=True)
    q_way = _resolve(arm, waypoints)
    ticks = [0]
    for k in range(1, len(waypoints)):
        given = waypoints[k].duration
        needed = float(min_duration(q_way[k - 1], q_way[k], vmax, amax)) if given is None else given
        ticks.append(ticks[-1] + max(1, math.ceil(needed / period - 1e-9)))
    if ticks[-1] >= MAX_CLOCK_SAMPLES:
        raise InvalidArgumentError(
            "waypoints", f"a cycle of at most {MAX_CLOCK_SAMPLES} periods", f"{ticks[-1]} periods"
        )
    times = np.arange(ticks[-1] + 1, dtype=np.float64) * period
    q = np.empty((times.size, 4))
    dq = np.empty_like(q)
    ddq = np.empty_like(q)
    for k in range(1, len(waypoints)):
        lo, hi = ticks[k - 1], ticks[k]
        # Local time from the segment's start, so its last sample is its duration
        # exactly (tau = 1, at rest on the waypoint, whatever the rounding of lo * period).
        local = np.arange(hi - lo + 1, dtype=np.float64) * period
        segment = cycloidal(q_way[k - 1], q_way[k], local[-1], local)
        q[lo : hi + 1], dq[lo : hi + 1], ddq[lo : hi + 1] = segment.q, segment.dq, segment.ddq
    arrival = np.array(ticks, dtype=np.float64) * period
    q_way.setflags(write=False)
    arrival.setflags(write=False)
    return HarvestCycle(
        Trajectory(times, q, dq, ddq), tuple(w.name for w in waypoints), q_way, arrival, period
    )
