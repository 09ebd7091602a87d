"""The harvest cycle: waypoints at rest joined by cycloidal segments and straight lines."""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Literal, NamedTuple

import numpy as np
import pinocchio as pin

from .._errors import (
    CukekinError,
    IKNotConverged,
    InvalidArgumentError,
    ShapeError,
    UnreachableTarget,
)
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_int, as_transform, describe, frozen_copy
from ..collision import CollisionChecker, plan_path
from ..cucumber import CucumberArm, approach_column
from ..model import Arm
from ._clock import CAN_PERIOD, MAX_CLOCK_SAMPLES, whole_ticks
from ._cycloid import cycloidal, min_duration
from ._line import (
    TIME_LAWS,
    TimeLaw,
    check_checker,
    line_move,
    rate_limits,
    require_rate_bound,
)
from ._profile import rest_profile
from ._retarget import sample_profiles
from ._trajectory import Trajectory
from ._via import limits, via_moves

__all__ = ["CycleLeg", "HarvestCycle", "Leg", "Waypoint", "approach_axis", "plan_cycle"]


@dataclass(frozen=True)
class Waypoint:
    """A rest point of a cycle: joint angles, or a tool position or pose to solve by IK.

    Attributes:
        name: A label ("home", "grasp", ...).
        q: Joint angles [rad], one per joint of the arm; or None.
        position: Tool position in the base frame [m], 3 values; or None.
        pose: Tool pose in the base frame (``transform_tool_to_base``), a
            4x4 transform [m] or a ``pinocchio.SE3``, for an arm of 6 or more
            joints; or None. Its approach axis (the tool frame's z column for
            such an arm, :func:`approach_axis`) is the direction of the
            ``approach`` and ``retreat`` lines, and the tool keeps the pose's
            orientation along them. Kept as 16 values, row by row.
        pitch: The cucumber arm's wrist constraint theta2 + theta3 + theta4
            [rad] for ``position`` (0 for any other arm).
        duration: Duration of the joint move that arrives here [s] > 0; None
            to use the shortest one within the limits.
        approach: Arrive on a straight tool line this long [m] > 0 along the
            approach axis (see :func:`approach_axis`), from a stop that far
            before the waypoint; None for a joint move all the way.
        retreat: Leave on a straight tool line this long [m] > 0 back along
            the approach axis, before the joint move to the next waypoint.
        touches: Names of obstacles the gripper may touch at this waypoint
            (the fruit it grasps): a collision check leaves them out of the
            approach and retreat lines and of the rest here.
    """

    name: str
    q: tuple[float, ...] | None = None
    position: tuple[float, ...] | None = None
    pitch: float = 0.0
    duration: float | None = None
    approach: float | None = None
    retreat: float | None = None
    touches: tuple[str, ...] = ()
    pose: Any = None  # a 4x4 or SE3 given; kept as a tuple of 16 floats

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidArgumentError("name", "a non-empty string", describe(self.name))
        given = [v is not None for v in (self.q, self.position, self.pose)]
        if sum(given) != 1:
            raise InvalidArgumentError(
                "q", "exactly one of q, position and pose", f"waypoint {self.name!r}"
            )
        if self.pose is not None:
            pose = self.pose.homogeneous if isinstance(self.pose, pin.SE3) else self.pose
            values = as_float_array(pose, "pose", expected="a 4x4 transform or a pinocchio.SE3")
            if values.shape == (16,):  # the stored form: a copy or a pickle of a Waypoint
                values = values.reshape(4, 4)
            matrix = as_transform(values, "pose")
            object.__setattr__(self, "pose", tuple(float(v) for v in matrix.ravel()))
        if self.q is not None:
            q = as_float_array(self.q, "q")
            if q.ndim != 1 or q.shape[0] == 0:
                raise ShapeError("q", "joint angles [rad] of shape (J,)", f"shape {q.shape}")
            object.__setattr__(self, "q", tuple(float(v) for v in q))
        if self.position is not None:
            p = as_float_array(self.position, "position", last=3)
            if p.shape != (3,):
                raise ShapeError("position", "3 coordinates [m]", f"shape {p.shape}")
            object.__setattr__(self, "position", tuple(float(v) for v in p))
        object.__setattr__(self, "pitch", as_float(self.pitch, "pitch"))
        touches = self.touches
        if isinstance(touches, str) or not all(isinstance(t, str) for t in touches):
            raise InvalidArgumentError("touches", "a tuple of obstacle names", describe(touches))
        object.__setattr__(self, "touches", tuple(touches))
        for attr in ("duration", "approach", "retreat"):
            if getattr(self, attr) is not None:
                object.__setattr__(self, attr, as_float(getattr(self, attr), attr, positive=True))


def approach_axis(arm: Arm, q: FloatArray) -> FloatArray:
    """The tool's approach direction at ``q``, a unit vector in the base frame.

    For the cucumber arm it is the wrist link's direction, the tool frame's x
    axis (``fk(q)[:3, 0]``: horizontal at pitch 0, tilted up by the pitch, in
    the arm's vertical plane); the D-H a-vector (z) of its tool frame is the
    normal of the wrist link, not a direction to approach along. For any
    other arm it is the tool frame's z axis (``fk(q)[:3, 2]``), the flange
    normal of the usual D-H and URDF conventions.

    Args:
        arm: The arm.
        q: Joint angles [rad], shape ``(n,)``.

    Returns:
        Shape ``(3,)``.

    Raises:
        InvalidArgumentError: ``arm`` is not an :class:`Arm`, or ``q`` is not
            finite real numbers.
        ShapeError: ``q`` is not one configuration ``(n,)``.
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm (e.g. cukekin.CucumberArm())", describe(arm))
    transform = arm.fk(q)
    if transform.shape != (4, 4):
        raise ShapeError("q", f"one configuration, shape ({arm.n},)", f"shape {np.shape(q)}")
    axis: FloatArray = np.array(transform[:3, approach_column(arm)])
    return axis


CycleLeg = Literal["waypoint", "retreat", "approach start", "approach", "joint move"]
"""A part of a cycle's way into a waypoint.

``"waypoint"``: solving the waypoint's position; ``"retreat"``: the line out of
the waypoint before it, back to its retreat end; ``"approach start"``: solving
the point an approach line starts from and the joint move there;
``"approach"``: the line into the waypoint; ``"joint move"``: the joint move
into the waypoint.
"""


class Leg(NamedTuple):
    """One leg of a planned cycle.

    Attributes:
        waypoint: The name of the waypoint the leg leads to (a retreat: the
            waypoint it leaves).
        leg: Which leg (see :data:`CycleLeg`).
        start: When it starts [s].
        end: When it ends [s].
        touches: Names of the obstacles the gripper may touch on this leg
            (the fruit it grasps, from the waypoints' ``touches``): a
            collision check of the cycle leaves them out here.
    """

    waypoint: str
    leg: str
    start: float
    end: float
    touches: tuple[str, ...] = ()


@dataclass(frozen=True, eq=False, repr=False, init=False)
class HarvestCycle(Trajectory):
    """A planned cycle: the whole :class:`Trajectory` on the clock, with its waypoints.

    It is the trajectory itself (``cycle.q``, ``cycle.save(...)``,
    ``check_limits(cycle, arm)``); ``cycle.trajectory`` is kept and is the
    cycle. Its ``waypoint_times`` are the arrival times.

    Attributes:
        names: Waypoint names, in order.
        q_waypoints: Joint angles at the waypoints [rad], shape ``(K, n)``.
        arrival_times: When each waypoint is reached [s], shape ``(K,)``
            (0 for the first).
        period: The clock period [s].
        legs: The legs of the cycle in order (:class:`Leg`: waypoint, leg,
            start and end times, and what the gripper may touch on it);
            ``()`` when not given. ``checker.check(cycle)`` honours their
            ``touches`` (see :attr:`allowed_contacts`).

    The arrays are read-only copies owned by the cycle.

    Raises:
        InvalidArgumentError: a field of the wrong type, a non-finite value,
            or a period that is not > 0.
        ShapeError: ``q_waypoints`` not one row per name, or not one column per
            joint of the trajectory.
    """

    names: tuple[str, ...] = field(init=False)
    q_waypoints: FloatArray = field(init=False, repr=False)
    arrival_times: FloatArray = field(init=False)
    period: float = field(init=False)
    legs: tuple[Leg, ...] = field(init=False)

    def __init__(
        self,
        trajectory: Trajectory,
        names: Sequence[str],
        q_waypoints: ArrayLike,
        arrival_times: ArrayLike,
        period: float,
        legs: Sequence[Leg] = (),
    ) -> None:
        if not isinstance(trajectory, Trajectory):
            raise InvalidArgumentError("trajectory", "a Trajectory", describe(trajectory))
        for name, value in trajectory._fields().items():
            object.__setattr__(self, name, value)
        Trajectory.__post_init__(self)
        if not isinstance(names, (tuple, list)) or not all(isinstance(n, str) for n in names):
            raise InvalidArgumentError("names", "a tuple of waypoint names (str)", describe(names))
        q = frozen_copy(as_float_array(q_waypoints, "q_waypoints"))
        joints = self.n_joints
        if q.shape != (len(names), joints):
            raise ShapeError(
                "q_waypoints", f"shape ({len(names)}, {joints}): one row per name", f"{q.shape}"
            )
        times = frozen_copy(as_float_array(arrival_times, "arrival_times"))
        if times.shape != (len(names),):
            raise ShapeError(
                "arrival_times", f"shape ({len(names)},): one per name", f"shape {times.shape}"
            )
        if not isinstance(legs, (tuple, list)) or not all(isinstance(g, Leg) for g in legs):
            raise InvalidArgumentError("legs", "a tuple of Leg", describe(legs))
        for g in legs:
            touches = g.touches
            if isinstance(touches, str) or not all(isinstance(t, str) for t in touches):
                raise InvalidArgumentError(
                    "legs", "legs whose touches are a tuple of obstacle names", repr(g)
                )
            if not (math.isfinite(g.start) and math.isfinite(g.end) and g.start <= g.end):
                raise InvalidArgumentError("legs", "legs with finite start <= end [s]", repr(g))
        legs = [g._replace(touches=tuple(g.touches)) for g in legs]
        object.__setattr__(self, "names", tuple(str(n) for n in names))
        object.__setattr__(self, "q_waypoints", q)
        object.__setattr__(self, "arrival_times", times)
        object.__setattr__(self, "period", as_float(period, "period", positive=True))
        object.__setattr__(self, "legs", tuple(legs))

    @property
    def trajectory(self) -> Trajectory:
        """The cycle's trajectory: the cycle itself (kept from when it was a field)."""
        return self

    def __reduce__(self) -> tuple[Any, ...]:
        plain = Trajectory(**self._fields())
        return (
            HarvestCycle,
            (plain, self.names, self.q_waypoints, self.arrival_times, self.period, self.legs),
        )

    def __str__(self) -> str:
        return f"HarvestCycle of {len(self.names)} waypoints: {self._summary()}"

    def __repr__(self) -> str:
        return f"<HarvestCycle of {len(self.names)} waypoints: {self._summary()}>"

    @property
    def allowed_contacts(self) -> tuple[tuple[int, int, tuple[str, ...]], ...]:
        """Where the gripper may touch what: ``(first sample, last sample, names)`` per leg.

        :meth:`cukekin.CollisionChecker.check` reads it: the samples of a leg
        (both ends included) are checked without the leg's ``touches``; the
        others against the whole scene.
        """
        return tuple(
            (round(leg.start / self.period), round(leg.end / self.period), leg.touches)
            for leg in self.legs
            if leg.touches
        )

    def sample_index(self, name: str) -> int:
        """Index of the sample at which waypoint ``name`` is reached."""
        if not isinstance(name, str) or name not in self.names:
            raise InvalidArgumentError("name", f"one of {list(self.names)}", repr(name))
        return round(float(self.arrival_times[self.names.index(name)]) / self.period)


def _solve(arm: Arm, position: FloatArray, pitch: float, near: FloatArray | None) -> FloatArray:
    """IK of one tool position, seeded by ``near``: the arm's own (closed form or numerical)."""
    try:
        return np.array(arm.ik(position, pitch=pitch, q_near=near, strict=True).q)
    except IKNotConverged as exc:
        raise UnreachableTarget(
            position.tolist(),
            f"the numerical IK did not converge (residual {exc.residual:.3e} m)",
        ) from exc


def _pitch(arm: Arm, q: FloatArray) -> float:
    """The pitch a line from ``q`` holds: the cucumber arm's theta2 + theta3 + theta4, else 0."""
    return arm.pitch_of(q) if isinstance(arm, CucumberArm) else 0.0


class _Builder:
    """Concatenates segments on the clock, each on its own local time."""

    def __init__(
        self,
        arm: Arm,
        q0: FloatArray,
        vmax: FloatArray,
        amax: FloatArray,
        period: float,
        law: TimeLaw = "cycloid",
        jmax: FloatArray | None = None,
        checker: CollisionChecker | None = None,
        timeout: float = 1.0,
        seed: int = 0,
    ):
        self.arm, self.vmax, self.amax, self.period = arm, vmax, amax, period
        self.law, self.jmax = law, jmax
        self.checker, self.timeout, self.seed = checker, timeout, seed
        self.current = q0
        self.ticks = 0
        self.pieces: list[tuple[FloatArray, FloatArray, FloatArray]] = [
            (q0[None, :], np.zeros((1, q0.size)), np.zeros((1, q0.size)))
        ]

    def _grow(self, ticks: int) -> None:
        if self.ticks + ticks >= MAX_CLOCK_SAMPLES:
            raise InvalidArgumentError(
                "waypoints", f"a cycle of at most {MAX_CLOCK_SAMPLES} periods", "a longer one"
            )
        self.ticks += ticks

    def _fastest_move(self, goal: FloatArray, duration: float | None) -> Trajectory:
        """Every joint on its time-optimal profile, stretched to the slowest's time."""
        jerk = np.full(goal.size, np.inf) if self.jmax is None else self.jmax
        spans = [
            (float(a), float(b), float(v), float(c), float(j))
            for a, b, v, c, j in zip(self.current, goal, self.vmax, self.amax, jerk, strict=True)
        ]
        shortest = max(rest_profile(a, b, 0.0, v, c, j).duration for a, b, v, c, j in spans)
        if duration is not None and duration < shortest * (1.0 - 1e-12):
            raise InvalidArgumentError(
                "duration",
                f"at least {shortest!r} s (the time-optimal move within the limits)",
                repr(duration),
            )
        target = shortest if duration is None else duration
        if not target < MAX_CLOCK_SAMPLES * self.period:
            raise InvalidArgumentError(
                "waypoints",
                f"a cycle of at most {MAX_CLOCK_SAMPLES} periods of {self.period!r} s",
                f"a segment of {target!r} s",
            )
        profiles = [rest_profile(a, b, target, v, c, j) for a, b, v, c, j in spans]
        return sample_profiles(profiles, goal, self.period, (), at_least=target)

    def _checker(self, touches: tuple[str, ...]) -> CollisionChecker | None:
        if self.checker is None or not touches:
            return self.checker
        present = [name for name in dict.fromkeys(touches) if name in self.checker.scene.names]
        return self.checker.without(*present) if present else self.checker

    def planned_move(
        self, goal: FloatArray, duration: float | None, touches: tuple[str, ...]
    ) -> None:
        """A joint move around the scene: planned, timed through its waypoints, checked."""
        checker = self._checker(touches)
        if checker is None:
            self.joint_move(goal, duration)
            return
        path = plan_path(checker, self.current, goal, timeout=self.timeout, seed=self.seed)
        if path.shape[0] == 2:  # the straight segment is free: a cycloid stays on it
            self.joint_move(goal, duration)
            return
        move = via_moves(
            path, arm=self.arm, vmax=self.vmax, amax=self.amax, jmax=self.jmax, period=self.period
        )
        if checker.check(move).ok:
            self._grow(move.n_samples - 1)
            self.pieces.append((move.q[1:], move.dq[1:], move.ddq[1:]))
            self.current = np.array(goal)
            return
        for waypoint in path[1:]:
            self.joint_move(np.array(waypoint), None)

    def joint_move(self, goal: FloatArray, duration: float | None) -> None:
        if self.law == "time-optimal":
            move = self._fastest_move(goal, duration)
            self._grow(move.n_samples - 1)
            self.pieces.append((move.q[1:], move.dq[1:], move.ddq[1:]))
            self.current = np.array(goal)
            return
        with np.errstate(over="ignore"):
            shortest = float(min_duration(self.current, goal, self.vmax, self.amax))
        if duration is None:
            duration = shortest
        elif duration < shortest * (1.0 - 1e-12):  # a cycloid this short leaves the limits
            raise InvalidArgumentError(
                "duration",
                f"at least {shortest!r} s (the shortest cycloid within vmax and amax)",
                repr(duration),
            )
        if not duration < MAX_CLOCK_SAMPLES * self.period:
            raise InvalidArgumentError(
                "waypoints",
                f"a cycle of at most {MAX_CLOCK_SAMPLES} periods of {self.period!r} s "
                "(check vmax, amax and period)",
                f"a segment of {duration!r} s",
            )
        ticks = max(1, int(whole_ticks(duration, self.period)))
        self._grow(ticks)
        # Local time from the segment's start, so its last sample is its duration
        # exactly (tau = 1, at rest on the waypoint, whatever the rounding).
        local = np.arange(ticks + 1, dtype=np.float64) * self.period
        move = cycloidal(self.current, goal, local[-1], local)
        self.pieces.append((move.q[1:], move.dq[1:], move.ddq[1:]))
        self.current = np.array(goal)

    def line(self, goal: FloatArray, touches: tuple[str, ...] = ()) -> None:
        pitch = _pitch(self.arm, self.current)
        move = line_move(
            self.arm,
            self.current,
            goal,
            vmax=self.vmax,
            amax=self.amax,
            period=self.period,
            pitch=pitch,
            jmax=self.jmax,
            law=self.law,
            checker=self._checker(touches),
        )
        self._grow(move.n_samples - 1)
        self.pieces.append((move.q[1:], move.dq[1:], move.ddq[1:]))
        self.current = np.array(move.q[-1])

    def trajectory(self, arrival: FloatArray) -> Trajectory:
        q, dq, ddq = (np.concatenate([p[i] for p in self.pieces]) for i in range(3))
        times = np.arange(q.shape[0], dtype=np.float64) * self.period
        return Trajectory(
            times, q, dq, ddq, joint_names=self.arm.joint_names, waypoint_times=arrival
        )


def _pose(wp: Waypoint) -> FloatArray | None:
    """A waypoint's pose, 4x4 [m], or None."""
    return None if wp.pose is None else np.array(wp.pose).reshape(4, 4)


def _require_pose_arm(arm: Arm, wp: Waypoint) -> None:
    if wp.pose is not None and (arm.n < 6 or isinstance(arm, CucumberArm)):
        raise InvalidArgumentError(
            "pose",
            f"a waypoint pose on an arm of 6 or more joints (this one has {arm.n}: "
            "give its position, and the pitch for the cucumber arm)",
            f"waypoint {wp.name!r}",
        )


def _resolve(arm: Arm, wp: Waypoint, near: FloatArray | None) -> FloatArray:
    if wp.q is not None:
        return arm.require_within_limits(np.array(wp.q), "q")
    pose = _pose(wp)
    if pose is not None:
        return _solve_pose(arm, pose, near)
    return _solve(arm, np.array(wp.position), wp.pitch, near)


def _solve_pose(arm: Arm, pose: FloatArray, near: FloatArray | None) -> FloatArray:
    """IK of one tool pose, seeded by ``near`` (the numerical IK of an arm of 6+ joints)."""
    try:
        return np.array(arm.ik(pose, q_near=near, strict=True).q)
    except IKNotConverged as exc:
        raise UnreachableTarget(
            pose[:3, 3].tolist(),
            f"the numerical IK did not converge on the pose (residual {exc.residual:.3e})",
        ) from exc


def plan_cycle(
    arm: Arm,
    waypoints: Sequence[Waypoint],
    *,
    vmax: ArrayLike | None = None,
    amax: ArrayLike | None = None,
    period: float = CAN_PERIOD,
    law: TimeLaw = "cycloid",
    jmax: ArrayLike | None = None,
    checker: CollisionChecker | None = None,
    timeout: float = 1.0,
    seed: int = 0,
) -> HarvestCycle:
    """Plan a cycle through ``waypoints``, at rest at each, for any arm.

    Each joint move is a cycloid, as long as the waypoint's ``duration`` or
    the shortest one within ``vmax`` and ``amax`` (:func:`min_duration`),
    rounded up to whole clock periods so every waypoint falls on a tick. A
    waypoint equal to the previous one holds for its duration (one period by
    default). A waypoint's ``approach`` and ``retreat`` add straight tool lines
    (:func:`line_move`, timed by the limits) into and out of it. Cartesian
    waypoints are solved by the IK seeded with the configuration before them:
    the closed form for the cucumber arm, the numerical IK for any other arm.

    Args:
        arm: The arm (:class:`cukekin.CucumberArm` or any :class:`cukekin.Arm`).
        waypoints: Two or more waypoints; the first is the start.
        vmax: Joint velocity limits [rad/s], scalar or ``(n,)``; None for the
            arm's ``velocity_limit``.
        amax: Joint acceleration limits [rad/s^2], scalar or ``(n,)``; None
            for the arm's ``acceleration_limit``.
        period: Clock period [s] (10 ms, the CAN period, by default).
        law: The time law of every move: ``"cycloid"`` (the paper's, as
            above) or ``"time-optimal"``: each joint move puts every joint
            on its time-optimal profile (jerk-limited with ``jmax``),
            stretched so that all arrive together, and the lines are timed
            by the TOPP kernel (:func:`line_move`'s ``law``).
        jmax: Joint jerk limits [rad/s^3] for ``law="time-optimal"``, a
            scalar or ``(n,)``; None for none.
        checker: A :class:`cukekin.CollisionChecker` of this arm, or None.
            With it, the approach and retreat lines are checked (leaving out
            the waypoints' ``touches``), and each joint move is planned
            around the scene by :func:`cukekin.plan_path`: a free straight
            segment stays a cycloid; a detour is timed by
            :func:`cukekin.via_moves` through the planned waypoints, or, where
            that smooth motion leaves the proven segments and collides, by
            cycloids resting at each of them.
        timeout: Planning time limit [s] of each joint move (with a checker).
        seed: Seed of the planner (the same seed, the same cycle).

    Returns:
        A :class:`HarvestCycle` (a :class:`Trajectory`), its ``legs`` the
        times of each leg.

    Raises:
        UnreachableTarget: a Cartesian waypoint or a line cannot be reached.
            An error raised while planning a leg has ``waypoint`` (its name)
            and ``leg`` (a :data:`CycleLeg`: ``"approach start"``,
            ``"retreat"``, ...) attributes, and its message names both.
        PlanningFailed: with a checker, a line collides, or no collision-free
            joint move was found (the message names the pair).
        JointLimitError: a joint waypoint is outside the limits.
        InvalidArgumentError: fewer than two waypoints, an approach on the
            first, bad limits or period.
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm", describe(arm))
    try:
        waypoints = tuple(waypoints)
    except TypeError:  # not iterable
        raise InvalidArgumentError(
            "waypoints", "a sequence of two or more Waypoint", describe(waypoints)
        ) from None
    if len(waypoints) < 2 or not all(isinstance(w, Waypoint) for w in waypoints):
        raise InvalidArgumentError("waypoints", "two or more Waypoint", describe(waypoints))
    if waypoints[0].approach is not None:
        raise InvalidArgumentError(
            "waypoints", "no approach on the first waypoint (the start)", waypoints[0].name
        )
    for wp in waypoints:
        _require_pose_arm(arm, wp)
    period = as_float(period, "period", positive=True)
    check_checker(checker, arm)
    timeout = as_float(timeout, "timeout", positive=True)
    seed = as_int(seed, "seed", minimum=0)
    v_lim, a_lim = rate_limits(arm, vmax, amax)
    if law not in TIME_LAWS:
        raise InvalidArgumentError("law", f"one of {list(TIME_LAWS)}", repr(law))
    if law == "cycloid" and jmax is not None:
        raise InvalidArgumentError(
            "jmax",
            "None with law='cycloid' (pass law='time-optimal' to limit the jerk)",
            repr(jmax),
        )
    j_lim = None if jmax is None else limits(jmax, "jmax", arm.n)
    if law == "time-optimal":
        require_rate_bound(v_lim, a_lim, "law='time-optimal'", both=True)
    elif any(w.duration is None or w.approach or w.retreat for w in waypoints[1:]) or (
        waypoints[0].retreat
    ):
        require_rate_bound(v_lim, a_lim, "the shortest durations of the moves", both=False)
    with _leg(waypoints[0].name, "waypoint"):
        q_way = [_resolve(arm, waypoints[0], None)]
    build = _Builder(arm, q_way[0], v_lim, a_lim, period, law, j_lim, checker, timeout, seed)
    ticks = [0]
    legs: list[Leg] = []

    def leg(name: str, kind: CycleLeg, begun: int, touches: tuple[str, ...] = ()) -> None:
        touched = tuple(dict.fromkeys(touches))
        legs.append(Leg(name, kind, begun * period, build.ticks * period, touched))

    for k in range(1, len(waypoints)):
        before, wp = waypoints[k - 1], waypoints[k]
        leaving: tuple[str, ...] = before.touches
        if before.retreat is not None:
            begun = build.ticks
            with _leg(before.name, "retreat"):
                here = np.array(arm.fk(build.current)[:3, 3])
                axis = approach_axis(arm, build.current)
                build.line(here - before.retreat * axis, before.touches)
            leg(before.name, "retreat", begun, before.touches)
            leaving = ()
        with _leg(wp.name, "waypoint"):
            q = _resolve(arm, wp, build.current)
        begun = build.ticks
        if wp.approach is None:
            with _leg(wp.name, "joint move"):
                build.planned_move(q, wp.duration, leaving + wp.touches)
            leg(wp.name, "joint move", begun, leaving + wp.touches)
        else:
            goal = np.array(arm.fk(q)[:3, 3]) if wp.position is None else np.array(wp.position)
            pose = _pose(wp)
            with _leg(wp.name, "approach start"):
                start_point = goal - wp.approach * approach_axis(arm, q)
                if pose is not None:  # the same orientation, back along the pose's axis
                    before_pose = pose.copy()
                    before_pose[:3, 3] = start_point
                    pre = _solve_pose(arm, before_pose, q)
                else:
                    pre = _solve(arm, start_point, _pitch(arm, q), q)
                build.planned_move(pre, wp.duration, leaving)
            leg(wp.name, "approach start", begun, leaving)
            begun = build.ticks
            with _leg(wp.name, "approach"):
                build.line(goal, wp.touches)
            leg(wp.name, "approach", begun, wp.touches)
        q_way.append(build.current)
        ticks.append(build.ticks)
    arrival = np.array(ticks, dtype=np.float64) * period
    return HarvestCycle(
        build.trajectory(arrival),
        tuple(w.name for w in waypoints),
        np.array(q_way),
        arrival,
        period,
        tuple(legs),
    )


@contextmanager
def _leg(waypoint: str, leg: CycleLeg) -> Iterator[None]:
    """Name the waypoint and the leg in a CukekinError raised inside (attributes and message).

    The error keeps its type and data and gains ``waypoint`` and ``leg``. Its
    message is prefixed ("waypoint 'grasp', approach start: ..."), but a bad
    argument's message keeps its head (the argument's name) and is suffixed.
    """
    try:
        yield
    except CukekinError as error:
        if getattr(error, "waypoint", None) is None:
            error.waypoint, error.leg = waypoint, leg  # type: ignore[attr-defined]
            where = f"waypoint {waypoint!r}, {leg}"
            text = str(error)
            named = isinstance(error, InvalidArgumentError)
            error.args = (f"{text} ({where})" if named else f"{where}: {text}",)
        raise
