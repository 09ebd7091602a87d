"""Checks of a sampled trajectory: joint limits on the samples, the tool's path, keep-out zones."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, BoolArray, FloatArray
from .._validate import as_float, as_float_array, describe
from ..model._arm import Arm
from ._trajectory import Trajectory

__all__ = [
    "KeepOutBox",
    "KeepOutHalfSpace",
    "LimitCheck",
    "PathCheck",
    "check_limits",
    "check_path",
]


def _vector3(value: Any, name: str) -> FloatArray:
    array = as_float_array(value, name, last=3)
    if array.shape != (3,):
        raise ShapeError(name, "3 coordinates [m]", f"shape {array.shape}")
    array = array.copy()
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class KeepOutBox:
    """An axis-aligned box in the base frame the tool must not enter.

    Attributes:
        lower: Lower corner [m], 3 values (stored as a read-only array).
        upper: Upper corner [m], 3 values, each above ``lower``.
    """

    lower: ArrayLike
    upper: ArrayLike

    def __post_init__(self) -> None:
        object.__setattr__(self, "lower", _vector3(self.lower, "lower"))
        object.__setattr__(self, "upper", _vector3(self.upper, "upper"))
        if not (np.asarray(self.lower) < np.asarray(self.upper)).all():
            raise InvalidArgumentError(
                "upper", "each coordinate above lower", repr(np.asarray(self.upper).tolist())
            )

    def contains(self, points: FloatArray) -> BoolArray:
        """Whether each point [m], shape ``(..., 3)``, lies inside (boundary included)."""
        lower, upper = np.asarray(self.lower), np.asarray(self.upper)
        return np.asarray(((points >= lower) & (points <= upper)).all(axis=-1))


@dataclass(frozen=True, eq=False)
class KeepOutHalfSpace:
    """The side of a plane the tool must not cross: points with n . p > offset.

    A plant row in front of the robot at x = 0.9 m is
    ``KeepOutHalfSpace(normal=(1, 0, 0), offset=0.9)``.

    Attributes:
        normal: Plane normal pointing into the forbidden side, 3 values.
        offset: n . p on the plane [m] (``normal`` is normalised first).
    """

    normal: ArrayLike
    offset: float

    def __post_init__(self) -> None:
        normal = _vector3(self.normal, "normal")
        length = float(np.linalg.norm(normal))
        if length == 0.0:
            raise InvalidArgumentError("normal", "a non-zero vector", "(0, 0, 0)")
        normal = normal / length
        normal.setflags(write=False)
        object.__setattr__(self, "normal", normal)
        object.__setattr__(self, "offset", as_float(self.offset, "offset"))

    def contains(self, points: FloatArray) -> BoolArray:
        """Whether each point [m], shape ``(..., 3)``, is on the forbidden side."""
        return np.asarray(points @ np.asarray(self.normal) > self.offset)


KeepOut = KeepOutBox | KeepOutHalfSpace


@dataclass(frozen=True, eq=False)
class LimitCheck:
    """Joint limits checked on every sample.

    Attributes:
        ok: Whether every sample is within every given limit.
        velocity_ratio: Peak |dq| / vmax per joint, shape ``(..., J)`` (NaN
            when no vmax was given).
        acceleration_ratio: Peak |ddq| / amax per joint (NaN likewise).
        position_ok: Whether every sample is inside [lower, upper], shape
            ``(..., J)``.
    """

    ok: bool
    velocity_ratio: FloatArray
    acceleration_ratio: FloatArray
    position_ok: BoolArray


def _limit(value: Any, name: str, joints: int) -> FloatArray | None:
    if value is None:
        return None
    array = as_float_array(value, name)
    if array.ndim > 1 or (array.ndim == 1 and array.shape[0] != joints):
        raise ShapeError(name, f"a scalar or shape ({joints},)", f"shape {array.shape}")
    return array


def check_limits(
    trajectory: Trajectory,
    *,
    vmax: Any = None,
    amax: Any = None,
    lower: Any = None,
    upper: Any = None,
    rtol: float = 1e-9,
) -> LimitCheck:
    """Check a sampled trajectory against joint limits, sample by sample.

    Args:
        trajectory: The trajectory.
        vmax: Velocity limits [rad/s], scalar or ``(J,)``, or None.
        amax: Acceleration limits [rad/s^2], scalar or ``(J,)``, or None.
        lower: Lower position limits [rad], scalar or ``(J,)``, or None.
        upper: Upper position limits [rad], scalar or ``(J,)``, or None.
        rtol: Relative slack on the rate limits (a trajectory timed by
            :func:`min_duration` touches them).

    Returns:
        A :class:`LimitCheck`.
    """
    if not isinstance(trajectory, Trajectory):
        raise InvalidArgumentError("trajectory", "a Trajectory", describe(trajectory))
    joints = trajectory.n_joints
    v, a = _limit(vmax, "vmax", joints), _limit(amax, "amax", joints)
    lo, hi = _limit(lower, "lower", joints), _limit(upper, "upper", joints)
    nan = np.full((*trajectory.q.shape[:-2], joints), np.nan)
    v_ratio = nan if v is None else trajectory.peak_velocity() / v
    a_ratio = nan if a is None else trajectory.peak_acceleration() / a
    inside = np.ones_like(nan, dtype=bool)
    if lo is not None:
        inside &= (trajectory.q >= lo).all(axis=-2)
    if hi is not None:
        inside &= (trajectory.q <= hi).all(axis=-2)
    ok = bool(inside.all())
    for ratio in (v_ratio, a_ratio):
        if not np.isnan(ratio).all():
            ok = ok and bool((ratio <= 1.0 + rtol).all())
    return LimitCheck(ok, np.asarray(v_ratio), np.asarray(a_ratio), inside)


@dataclass(frozen=True, eq=False)
class PathCheck:
    """The tool's path through a trajectory.

    Attributes:
        positions: Tool positions in the base frame [m], shape ``(..., N, 3)``.
        in_limits: Whether each sample's joints are inside the arm's limits.
        collisions: Per sample and keep-out zone, whether the tool is inside
            it, shape ``(..., N, K)``.
        ok: In limits everywhere and in no zone anywhere.
    """

    positions: FloatArray
    in_limits: BoolArray
    collisions: BoolArray
    ok: bool

    @property
    def first_violation(self) -> int | None:
        """Index of the first bad sample of a single trajectory, or None."""
        bad = ~self.in_limits | self.collisions.any(axis=-1)
        flat = bad.reshape(-1, bad.shape[-1]).any(axis=0)
        return int(np.argmax(flat)) if flat.any() else None


def check_path(arm: Arm, trajectory: Trajectory, keep_out: Any = ()) -> PathCheck:
    """The tool positions of a trajectory (batch FK) and where they go wrong.

    Args:
        arm: The arm the trajectory drives.
        trajectory: Its ``q`` of shape ``(..., N, n)``.
        keep_out: Zones (:class:`KeepOutBox`, :class:`KeepOutHalfSpace`).

    Returns:
        A :class:`PathCheck`.
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm", describe(arm))
    if not isinstance(trajectory, Trajectory):
        raise InvalidArgumentError("trajectory", "a Trajectory", describe(trajectory))
    zones = tuple(keep_out)
    for zone in zones:
        if not isinstance(zone, (KeepOutBox, KeepOutHalfSpace)):
            raise InvalidArgumentError("keep_out", "KeepOutBox or KeepOutHalfSpace", describe(zone))
    positions = arm.fk(np.asarray(trajectory.q, dtype=np.float64))[..., :3, 3]
    in_limits = np.asarray(arm.within_limits(trajectory.q))
    if zones:
        collisions = np.stack([zone.contains(positions) for zone in zones], axis=-1)
    else:
        collisions = np.zeros((*positions.shape[:-1], 0), dtype=bool)
    ok = bool(in_limits.all() and not collisions.any())
    return PathCheck(positions, in_limits, collisions, ok)
