"""The harvest cycle: waypoints at rest joined by cycloidal segments and straight lines."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .._errors import InvalidArgumentError, ShapeError, UnreachableTarget
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_int, describe, frozen_copy
from ..collision import CollisionChecker, plan_path
from ..cucumber import CucumberArm
from ..ik import solve_ik
from ..model import Arm
from ._clock import CAN_PERIOD, MAX_CLOCK_SAMPLES, whole_ticks
from ._cycloid import cycloidal, min_duration
from ._line import TIME_LAWS, TimeLaw, check_checker, line_move, rate_limits
from ._profile import rest_profile
from ._retarget import sample_profiles
from ._trajectory import Trajectory
from ._via import limits, via_moves

__all__ = ["HarvestCycle", "Waypoint", "approach_axis", "plan_cycle"]


@dataclass(frozen=True)
class Waypoint:
    """A rest point of a cycle: joint angles, or a tool position to solve by IK.

    Attributes:
        name: A label ("home", "grasp", ...).
        q: Joint angles [rad], one per joint of the arm; or None.
        position: Tool position in the base frame [m], 3 values; or None.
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

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidArgumentError("name", "a non-empty string", describe(self.name))
        if (self.q is None) == (self.position is None):
            raise InvalidArgumentError(
                "q", "exactly one of q and position", f"waypoint {self.name!r}"
            )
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
    column = 0 if isinstance(arm, CucumberArm) else 2
    axis: FloatArray = np.array(transform[:3, column])
    return axis


@dataclass(frozen=True, eq=False)
class HarvestCycle:
    """A planned cycle.

    Attributes:
        trajectory: The whole cycle on the controller clock, ``q`` of shape
            ``(N, n)``, its ``waypoint_times`` the arrival times.
        names: Waypoint names, in order.
        q_waypoints: Joint angles at the waypoints [rad], shape ``(K, n)``.
        arrival_times: When each waypoint is reached [s], shape ``(K,)``
            (0 for the first).
        period: The clock period [s].

    The arrays are read-only copies owned by the cycle.

    Raises:
        InvalidArgumentError: a field of the wrong type, a non-finite value,
            or a period that is not > 0.
        ShapeError: ``names``, ``q_waypoints`` and ``arrival_times`` do not
            have one entry per waypoint, or ``q_waypoints`` not one value per
            joint of the trajectory.
    """

    trajectory: Trajectory
    names: tuple[str, ...]
    q_waypoints: FloatArray = field(repr=False)
    arrival_times: FloatArray
    period: float

    def __post_init__(self) -> None:
        if not isinstance(self.trajectory, Trajectory):
            raise InvalidArgumentError("trajectory", "a Trajectory", describe(self.trajectory))
        names = self.names
        if not isinstance(names, (tuple, list)) or not all(isinstance(n, str) for n in names):
            raise InvalidArgumentError("names", "a tuple of waypoint names (str)", describe(names))
        q = frozen_copy(as_float_array(self.q_waypoints, "q_waypoints"))
        joints = self.trajectory.n_joints
        if q.shape != (len(names), joints):
            raise ShapeError(
                "q_waypoints", f"shape ({len(names)}, {joints}): one row per name", f"{q.shape}"
            )
        times = frozen_copy(as_float_array(self.arrival_times, "arrival_times"))
        if times.shape != (len(names),):
            raise ShapeError(
                "arrival_times", f"shape ({len(names)},): one per name", f"shape {times.shape}"
            )
        object.__setattr__(self, "names", tuple(str(n) for n in names))
        object.__setattr__(self, "q_waypoints", q)
        object.__setattr__(self, "arrival_times", times)
        object.__setattr__(self, "period", as_float(self.period, "period", positive=True))

    @property
    def duration(self) -> float:
        """Length of the cycle [s]."""
        return float(self.arrival_times[-1])

    def sample_index(self, name: str) -> int:
        """Index of the sample at which waypoint ``name`` is reached."""
        if name not in self.names:
            raise InvalidArgumentError("name", f"one of {list(self.names)}", repr(name))
        return round(float(self.arrival_times[self.names.index(name)]) / self.period)


def _solve(arm: Arm, position: FloatArray, pitch: float, near: FloatArray | None) -> FloatArray:
    """IK of one tool position, seeded by ``near``: closed form, or numerical for any arm."""
    if isinstance(arm, CucumberArm):
        return np.array(arm.ik(position, pitch=pitch, q_near=near, strict=True).q)
    if pitch != 0.0:
        raise InvalidArgumentError(
            "pitch", "0.0 for an arm other than the cucumber arm", repr(pitch)
        )
    solution = solve_ik(arm, position, q_near=near)
    if not solution.all_ok:
        raise UnreachableTarget(
            position.tolist(),
            f"the numerical IK did not converge (residual {float(solution.error):.3e} m)",
        )
    return np.array(solution.q)


def _pitch(arm: Arm, q: FloatArray) -> float:
    """The pitch a line from ``q`` holds: the cucumber arm's theta2 + theta3 + theta4, else 0."""
    return float(q[1] + q[2] + q[3]) if isinstance(arm, CucumberArm) else 0.0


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
        if duration is None:
            with np.errstate(over="ignore"):
                duration = float(min_duration(self.current, goal, self.vmax, self.amax))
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


def _resolve(arm: Arm, wp: Waypoint, near: FloatArray | None) -> FloatArray:
    if wp.q is not None:
        return arm.require_within_limits(np.array(wp.q), "q")
    return _solve(arm, np.array(wp.position), wp.pitch, near)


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
        A :class:`HarvestCycle`.

    Raises:
        UnreachableTarget: a Cartesian waypoint or a line cannot be reached.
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
    period = as_float(period, "period", positive=True)
    check_checker(checker, arm)
    timeout = as_float(timeout, "timeout", positive=True)
    seed = as_int(seed, "seed", minimum=0)
    v_lim, a_lim = rate_limits(arm, vmax, amax)
    if law not in TIME_LAWS:
        raise InvalidArgumentError("law", f"one of {list(TIME_LAWS)}", repr(law))
    if law == "cycloid" and jmax is not None:
        raise InvalidArgumentError("jmax", "None with law='cycloid'", repr(jmax))
    j_lim = None if jmax is None else limits(jmax, "jmax", arm.n)
    if law == "time-optimal" and not np.isfinite(a_lim).all():
        raise InvalidArgumentError(
            "amax", "finite acceleration limits for law='time-optimal'", repr(a_lim.tolist())
        )
    q_way = [_resolve(arm, waypoints[0], None)]
    build = _Builder(arm, q_way[0], v_lim, a_lim, period, law, j_lim, checker, timeout, seed)
    ticks = [0]
    for k in range(1, len(waypoints)):
        before, wp = waypoints[k - 1], waypoints[k]
        leaving: tuple[str, ...] = before.touches
        if before.retreat is not None:
            here = np.array(arm.fk(build.current)[:3, 3])
            build.line(here - before.retreat * approach_axis(arm, build.current), before.touches)
            leaving = ()
        q = _resolve(arm, wp, build.current)
        if wp.approach is None:
            build.planned_move(q, wp.duration, leaving + wp.touches)
        else:
            goal = np.array(arm.fk(q)[:3, 3]) if wp.position is None else np.array(wp.position)
            pre = goal - wp.approach * approach_axis(arm, q)
            build.planned_move(_solve(arm, pre, _pitch(arm, q), q), wp.duration, leaving)
            build.line(goal, wp.touches)
        q_way.append(build.current)
        ticks.append(build.ticks)
    arrival = np.array(ticks, dtype=np.float64) * period
    q_array = np.array(q_way)
    q_array.setflags(write=False)
    arrival.setflags(write=False)
    return HarvestCycle(
        build.trajectory(arrival), tuple(w.name for w in waypoints), q_array, arrival, period
    )
