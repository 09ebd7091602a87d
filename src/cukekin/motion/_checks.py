"""Checks of a sampled trajectory: joint limits on the samples, the tool's path, keep-out zones."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, BoolArray, FloatArray
from .._validate import as_float, as_float_array, as_vector, describe, frozen, frozen_copy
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


class _Zone:
    """A keep-out zone: :meth:`contains` validates the points, ``_inside`` decides."""

    def contains(self, points: ArrayLike) -> BoolArray:
        """Whether each point lies in the zone (a box's boundary included).

        Args:
            points: Positions in the base frame [m], shape ``(..., 3)``.

        Returns:
            Booleans, shape ``(...)``.
        """
        return np.asarray(self._inside(as_float_array(points, "points", last=3)))

    def _inside(self, p: FloatArray) -> BoolArray:
        raise NotImplementedError


@dataclass(frozen=True, eq=False)
class KeepOutBox(_Zone):
    """An axis-aligned box in the base frame the tool must not enter.

    Attributes:
        lower: Lower corner [m], 3 values (stored as a read-only array).
        upper: Upper corner [m], 3 values, each above ``lower``.
    """

    lower: ArrayLike
    upper: ArrayLike

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "lower", as_vector(self.lower, "lower", 3, expected="3 coordinates [m]")
        )
        object.__setattr__(
            self, "upper", as_vector(self.upper, "upper", 3, expected="3 coordinates [m]")
        )
        if not (np.asarray(self.lower) < np.asarray(self.upper)).all():
            raise InvalidArgumentError(
                "upper", "each coordinate above lower", repr(np.asarray(self.upper).tolist())
            )

    def _inside(self, p: FloatArray) -> BoolArray:
        lower, upper = np.asarray(self.lower), np.asarray(self.upper)
        return np.asarray(((p >= lower) & (p <= upper)).all(axis=-1))


@dataclass(frozen=True, eq=False)
class KeepOutHalfSpace(_Zone):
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
        normal = as_vector(self.normal, "normal", 3, expected="3 coordinates [m]")
        scale = float(np.abs(normal).max())
        if scale == 0.0:
            raise InvalidArgumentError("normal", "a non-zero vector", "(0, 0, 0)")
        normal = normal / scale  # first: the norm of (1e300, 1e300, 0) overflows
        object.__setattr__(self, "normal", frozen(normal / float(np.linalg.norm(normal))))
        object.__setattr__(self, "offset", as_float(self.offset, "offset"))

    def _inside(self, p: FloatArray) -> BoolArray:
        return np.asarray(p @ np.asarray(self.normal) > self.offset)


def _booleans(value: Any, name: str) -> BoolArray:
    """``value`` as an array (a ragged list is our error); its dtype is checked by the caller."""
    try:
        return np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise InvalidArgumentError(name, "booleans", f"{describe(value)} ({exc})") from None


@dataclass(frozen=True, eq=False)
class LimitCheck:
    """Joint limits checked on every sample; the arrays are read-only copies.

    Attributes:
        ok: Whether every sample is within every checked limit.
        velocity_ratio: Peak |dq| / vmax per joint, shape ``(..., J)`` (NaN
            when velocities were not checked).
        acceleration_ratio: Peak |ddq| / amax per joint (NaN likewise).
        position_ok: Whether every sample is inside [lower, upper], shape
            ``(..., J)`` (True where positions were not checked).
        jerk_ratio: Peak |diff(ddq) / dt| / jmax per joint, shape ``(..., J)``
            (NaN when the jerk was not checked; an empty array given: not checked).
    """

    ok: bool
    velocity_ratio: FloatArray
    acceleration_ratio: FloatArray
    position_ok: BoolArray
    jerk_ratio: FloatArray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        if not isinstance(self.ok, (bool, np.bool_)):
            raise InvalidArgumentError("ok", "a bool", describe(self.ok))
        object.__setattr__(self, "ok", bool(self.ok))
        v = frozen_copy(
            as_float_array(self.velocity_ratio, "velocity_ratio", finite=False), np.float64
        )
        a = frozen_copy(
            as_float_array(self.acceleration_ratio, "acceleration_ratio", finite=False), np.float64
        )
        inside = _booleans(self.position_ok, "position_ok")
        if inside.dtype != np.bool_:
            raise InvalidArgumentError("position_ok", "booleans", describe(self.position_ok))
        if not v.shape == a.shape == inside.shape:
            raise ShapeError(
                "acceleration_ratio",
                f"the shape of velocity_ratio {v.shape}",
                f"{a.shape} (position_ok {inside.shape})",
            )
        object.__setattr__(self, "velocity_ratio", v)
        object.__setattr__(self, "acceleration_ratio", a)
        object.__setattr__(self, "position_ok", frozen_copy(inside, np.bool_))
        j = frozen_copy(as_float_array(self.jerk_ratio, "jerk_ratio", finite=False), np.float64)
        if j.size == 0 and v.size != 0:  # not given: not checked
            j = frozen_copy(np.full(v.shape, np.nan), np.float64)
        if j.shape != v.shape:
            raise ShapeError("jerk_ratio", f"the shape of velocity_ratio {v.shape}", f"{j.shape}")
        object.__setattr__(self, "jerk_ratio", j)

    def __reduce__(self) -> tuple[Any, ...]:
        # Through the constructor, so copies and pickles stay read-only (numpy pickles
        # an array without its read-only flag).
        fields = (
            self.ok,
            self.velocity_ratio,
            self.acceleration_ratio,
            self.position_ok,
            self.jerk_ratio,
        )
        return (LimitCheck, fields)


def _limit(value: Any, name: str, joints: int, positive: bool) -> FloatArray | None:
    """A limit per joint; an infinite one means none (a URDF arm's amax), NaN is refused."""
    if value is None:
        return None
    array = as_float_array(value, name, finite=False)
    if array.ndim > 1 or (array.ndim == 1 and array.shape[0] != joints):
        raise ShapeError(name, f"a scalar or shape ({joints},)", f"shape {array.shape}")
    if np.isnan(array).any():
        raise InvalidArgumentError(name, "limits, inf for none (not NaN)", repr(array.tolist()))
    if positive and not (array > 0.0).all():
        raise InvalidArgumentError(name, "limits > 0 (inf for none)", repr(array.tolist()))
    return array


def check_limits(
    trajectory: Trajectory,
    arm: Arm | None = None,
    *,
    vmax: ArrayLike | None = None,
    amax: ArrayLike | None = None,
    lower: ArrayLike | None = None,
    upper: ArrayLike | None = None,
    jmax: ArrayLike | None = None,
    rtol: float = 1e-9,
) -> LimitCheck:
    """Check a sampled trajectory against joint limits, sample by sample.

    The rates checked are the larger of the declared ``dq``/``ddq`` and the
    finite differences of ``q`` and ``dq`` between consecutive samples, so a
    jump between two samples fails the check whatever the declared rates say.

    ``check_limits(move, arm)`` checks the arm's joint, velocity and
    acceleration limits; a limit given by keyword replaces the arm's. With
    no arm, at least one limit must be given: a check of nothing is refused.

    Args:
        trajectory: The trajectory.
        arm: The arm whose limits to check (its ``lower``, ``upper``,
            ``velocity_limit``, ``acceleration_limit``), or None.
        vmax: Velocity limits [rad/s] > 0, scalar or ``(J,)``, or None; inf
            means no limit (as every limit here: a URDF arm's ``amax``).
        amax: Acceleration limits [rad/s^2] > 0, scalar or ``(J,)``, or None.
        lower: Lower position limits [rad], scalar or ``(J,)``, or None.
        upper: Upper position limits [rad], scalar or ``(J,)``, or None.
        jmax: Jerk limits [rad/s^3] > 0, scalar or ``(J,)``, or None (an arm
            has none: only a given one is checked). The jerk is the finite
            difference of the sampled accelerations, ``diff(ddq) / diff(t)``,
            as the time-optimal laws keep it.
        rtol: Relative slack on the rate limits, in [0, 1e-3] (a trajectory
            timed by :func:`min_duration` touches them).

    Returns:
        A :class:`LimitCheck`.

    Raises:
        InvalidArgumentError: no limits at all, a rate limit <= 0, a NaN
            limit, an arm with another joint count.
    """
    if not isinstance(trajectory, Trajectory):
        raise InvalidArgumentError("trajectory", "a Trajectory", describe(trajectory))
    joints = trajectory.n_joints
    if arm is not None:
        if not isinstance(arm, Arm):
            raise InvalidArgumentError("arm", "an Arm or None", describe(arm))
        if arm.n != joints:
            raise InvalidArgumentError("arm", f"an arm of {joints} joints", f"{arm.n} joints")
        vmax = arm.velocity_limit if vmax is None else vmax
        amax = arm.acceleration_limit if amax is None else amax
        lower = arm.lower if lower is None else lower
        upper = arm.upper if upper is None else upper
    if vmax is None and amax is None and lower is None and upper is None and jmax is None:
        raise InvalidArgumentError(
            "arm", "an Arm, or at least one of vmax, amax, jmax, lower, upper", "no limits to check"
        )
    rtol = as_float(rtol, "rtol", nonnegative=True)
    if rtol > 1e-3:
        raise InvalidArgumentError("rtol", "a relative slack in [0, 1e-3]", repr(rtol))
    v, a = _limit(vmax, "vmax", joints, True), _limit(amax, "amax", joints, True)
    lo, hi = _limit(lower, "lower", joints, False), _limit(upper, "upper", joints, False)
    j = _limit(jmax, "jmax", joints, True)
    nan = np.full((*trajectory.q.shape[:-2], joints), np.nan)
    v_peak, a_peak = _peak_rates(trajectory)
    with np.errstate(over="ignore"):  # inf: a limit too tiny for the motion (documented)
        v_ratio = nan if v is None else v_peak / v
        a_ratio = nan if a is None else a_peak / a
        j_ratio = nan if j is None else _peak_jerk(trajectory) / j
    inside = np.ones_like(nan, dtype=bool)
    if lo is not None:
        inside &= (trajectory.q >= lo).all(axis=-2)
    if hi is not None:
        inside &= (trajectory.q <= hi).all(axis=-2)
    ok = bool(inside.all())
    for limit, ratio in ((v, v_ratio), (a, a_ratio), (j, j_ratio)):
        if limit is not None:
            ok = ok and bool((ratio <= 1.0 + rtol).all())
    return LimitCheck(ok, np.asarray(v_ratio), np.asarray(a_ratio), inside, np.asarray(j_ratio))


def _peak_jerk(trajectory: Trajectory) -> FloatArray:
    """The largest ``|diff(ddq) / diff(t)|`` per joint (0 for fewer than two samples)."""
    ddq = trajectory.ddq
    shape = (*ddq.shape[:-2], ddq.shape[-1])
    if ddq.shape[-2] < 2:
        return np.zeros(shape)
    h = np.diff(np.asarray(trajectory.t, dtype=np.float64))[:, None]
    with np.errstate(over="ignore", invalid="ignore"):
        return np.asarray((np.abs(np.diff(ddq, axis=-2)) / h).max(axis=-2))


def _peak_rates(trajectory: Trajectory) -> tuple[FloatArray, FloatArray]:
    """The largest velocity and acceleration per joint, declared or between samples.

    The declared ``dq``/``ddq`` and the finite differences of ``q`` and ``dq`` between
    consecutive samples: on a motion that keeps its limits the mean rate over an interval
    is within them too, so a jump between samples (a hostile file, rates left at zero)
    shows here whatever ``dq`` says. Zero for a trajectory of no samples.
    """
    q, dq, ddq = trajectory.q, trajectory.dq, trajectory.ddq
    shape = (*q.shape[:-2], q.shape[-1])
    if q.shape[-2] == 0:
        return np.zeros(shape), np.zeros(shape)
    v_peak = np.abs(dq).max(axis=-2)
    a_peak = np.abs(ddq).max(axis=-2)
    if q.shape[-2] > 1:
        h = np.diff(np.asarray(trajectory.t, dtype=np.float64))[:, None]
        with np.errstate(over="ignore", invalid="ignore"):
            v_peak = np.maximum(v_peak, (np.abs(np.diff(q, axis=-2)) / h).max(axis=-2))
            a_peak = np.maximum(a_peak, (np.abs(np.diff(dq, axis=-2)) / h).max(axis=-2))
    return np.asarray(v_peak), np.asarray(a_peak)


@dataclass(frozen=True, eq=False)
class PathCheck:
    """The tool's path through a trajectory.

    Attributes:
        positions: Tool positions in the base frame [m], shape ``(..., N, 3)``.
        in_limits: Whether each sample's joints are inside the arm's limits,
            shape ``(..., N)``.
        collisions: Per sample and keep-out zone, whether the tool is inside
            it, shape ``(..., N, K)``.
        ok: In limits everywhere and in no zone anywhere.

    The arrays are read-only copies.
    """

    positions: FloatArray
    in_limits: BoolArray
    collisions: BoolArray
    ok: bool

    @property
    def first_violation(self) -> int | None:
        """Index of the first bad sample (over the whole batch), or None."""
        bad = ~self.in_limits | self.collisions.any(axis=-1)
        flat = bad.reshape(-1, bad.shape[-1]).any(axis=0)
        return int(np.argmax(flat)) if flat.any() else None

    def __post_init__(self) -> None:
        positions = as_float_array(self.positions, "positions")
        in_limits = _booleans(self.in_limits, "in_limits")
        collisions = _booleans(self.collisions, "collisions")
        for name, array in (("in_limits", in_limits), ("collisions", collisions)):
            if array.dtype != np.bool_:
                raise InvalidArgumentError(name, "booleans", describe(array))
        if positions.ndim < 2 or positions.shape[-1] != 3:
            raise ShapeError("positions", "shape (..., N, 3)", f"shape {positions.shape}")
        if in_limits.shape != positions.shape[:-1]:
            raise ShapeError(
                "in_limits",
                f"shape {positions.shape[:-1]}, one per sample of positions",
                f"shape {in_limits.shape}",
            )
        if collisions.shape[:-1] != positions.shape[:-1] or collisions.ndim != positions.ndim:
            raise ShapeError(
                "collisions",
                f"shape {(*positions.shape[:-1], 'K')}, K zones per sample of positions",
                f"shape {collisions.shape}",
            )
        if not isinstance(self.ok, (bool, np.bool_)):
            raise InvalidArgumentError("ok", "a bool", describe(self.ok))
        object.__setattr__(self, "positions", frozen_copy(positions, np.float64))
        object.__setattr__(self, "in_limits", frozen_copy(in_limits, np.bool_))
        object.__setattr__(self, "collisions", frozen_copy(collisions, np.bool_))
        object.__setattr__(self, "ok", bool(self.ok))

    def __reduce__(self) -> tuple[Any, ...]:
        # Through the constructor, so copies and pickles stay read-only.
        return (PathCheck, (self.positions, self.in_limits, self.collisions, self.ok))


def check_path(arm: Arm, trajectory: Trajectory, keep_out: Any = ()) -> PathCheck:
    """The tool positions of a trajectory (batch FK) and where they go wrong.

    Args:
        arm: The arm the trajectory drives.
        trajectory: Its ``q`` of shape ``(..., N, n)``.
        keep_out: A zone (:class:`KeepOutBox`, :class:`KeepOutHalfSpace`) or
            a sequence of zones.

    Returns:
        A :class:`PathCheck`.
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm", describe(arm))
    if not isinstance(trajectory, Trajectory):
        raise InvalidArgumentError("trajectory", "a Trajectory", describe(trajectory))
    if trajectory.n_joints != arm.n:
        raise InvalidArgumentError(
            "trajectory", f"a trajectory of {arm.n} joints", f"{trajectory.n_joints} joints"
        )
    if isinstance(keep_out, (KeepOutBox, KeepOutHalfSpace)):
        zones: tuple[Any, ...] = (keep_out,)
    else:
        try:
            zones = tuple(keep_out)
        except TypeError:
            raise InvalidArgumentError(
                "keep_out", "a zone or a sequence of zones", describe(keep_out)
            ) from None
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
