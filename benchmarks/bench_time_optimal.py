"""Time-optimal laws against TOPP-RA (paths) and Ruckig (jerk-limited, from a moving state).

Durations are on the 10 ms clock for cukekin (the last sample on a tick) and
as the libraries return them (continuous) for TOPP-RA; Ruckig's is rounded up
to the clock, as the issue states the target. Every ``ratio`` is cukekin's
duration over the baseline's from the same run. Needs the ``bench`` extra
(``pip install cukekin[bench]``: toppra, ruckig).
"""

from __future__ import annotations

import math

import numpy as np
import ruckig
import toppra
from toppra import algorithm, constraint

import cukekin as ck
from cukekin._core.motion import stop_profiles, via_plan

from .bench_motion import SWEEP, ZIGZAG

PERIOD = 0.01
_RNG = np.random.default_rng(7)
_ANGLES = np.linspace(0.0, 2.0 * np.pi, 25)
WAYPOINT_SETS: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {
    # five waypoints along a plant row, 0.5 rad/s and 1 rad/s^2 (the case)
    "sweep": (SWEEP, np.full(4, 0.5), np.full(4, 1.0)),
    # most joints turn back at every waypoint
    "reversing": (ZIGZAG, np.full(4, 0.5), np.full(4, 1.0)),
    # three waypoints across most of each joint's range
    "long": (
        np.array([[-1.4, 0.1, -1.5, 1.4], [1.4, 1.5, -0.1, -1.4], [-1.0, 0.3, -1.2, 0.9]]),
        np.full(4, 0.5),
        np.full(4, 1.0),
    ),
    # 25 waypoints on a smooth closed curve, with a little noise
    "many": (
        np.stack(
            [
                0.8 * np.sin(_ANGLES),
                0.7 + 0.3 * np.cos(_ANGLES),
                -0.9 + 0.3 * np.sin(2 * _ANGLES),
                0.2 * np.cos(_ANGLES),
            ],
            axis=1,
        )
        + _RNG.normal(0.0, 0.01, (25, 4)),
        np.full(4, 0.5),
        np.full(4, 1.0),
    ),
    # the sweep with a slow waist and a quick wrist
    "unequal": (SWEEP, np.array([0.3, 0.8, 0.5, 1.2]), np.array([0.6, 2.0, 1.0, 3.0])),
}


def toppra_via(waypoints: np.ndarray, vmax: np.ndarray, amax: np.ndarray) -> float:
    """TOPP-RA's duration on the clamped cubic spline through the waypoints [s]."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))])
    return _toppra(toppra.SplineInterpolator(s, waypoints, bc_type="clamped"), vmax, amax)


def _toppra(path: object, vmax: np.ndarray, amax: np.ndarray) -> float:
    limits = [
        constraint.JointVelocityConstraint(np.stack([-vmax, vmax], axis=1)),
        constraint.JointAccelerationConstraint(np.stack([-amax, amax], axis=1)),
    ]
    solver = algorithm.TOPPRA(limits, path, parametrizer="ParametrizeConstAccel")
    return float(solver.compute_trajectory().duration)


def _limits_met(move: ck.Trajectory, vmax: np.ndarray, amax: np.ndarray) -> None:
    slack = 1 + 1e-9
    if not (
        (np.abs(move.dq) <= vmax * slack).all()
        and (np.abs(move.ddq) <= amax * slack).all()
        and (np.abs(np.diff(move.q, axis=0)) <= vmax * PERIOD * slack).all()
        and (np.abs(np.diff(move.dq, axis=0)) <= amax * PERIOD * slack).all()
    ):
        raise AssertionError("a sample or a finite difference is past a limit")


class ViaTimeOptimal:
    """via_moves against TOPP-RA on the same clamped spline, same limits."""

    params = sorted(WAYPOINT_SETS)
    param_names = ["waypoints"]

    def setup(self, name: str) -> None:
        self.waypoints, self.vmax, self.amax = WAYPOINT_SETS[name]
        self.jmax = 10.0 * self.amax
        self.grid = int(np.clip(100 * (self.waypoints.shape[0] - 1), 300, 4000))  # via_moves'

    def time_cukekin(self, name: str) -> None:
        ck.via_moves(self.waypoints, vmax=self.vmax, amax=self.amax)

    def time_core(self, name: str) -> None:
        """The compiled planner alone (what via_moves calls after validating)."""
        via_plan(self.waypoints, self.vmax, self.amax, None, PERIOD, self.grid, 1e7)

    def time_cukekin_jerk_limited(self, name: str) -> None:
        ck.via_moves(self.waypoints, vmax=self.vmax, amax=self.amax, jmax=self.jmax)

    def time_toppra(self, name: str) -> None:
        toppra_via(self.waypoints, self.vmax, self.amax)

    def track_duration_cukekin(self, name: str) -> float:
        return ck.via_moves(self.waypoints, vmax=self.vmax, amax=self.amax).duration

    track_duration_cukekin.unit = "s"  # type: ignore[attr-defined]

    def track_duration_toppra(self, name: str) -> float:
        return toppra_via(self.waypoints, self.vmax, self.amax)

    track_duration_toppra.unit = "s"  # type: ignore[attr-defined]

    def track_ratio_to_toppra(self, name: str) -> float:
        return self.track_duration_cukekin(name) / self.track_duration_toppra(name)

    track_ratio_to_toppra.unit = "x"  # type: ignore[attr-defined]

    def track_toppra_peak_over_limits(self, name: str) -> float:
        """TOPP-RA's largest |dq| / vmax or |ddq| / amax on 2,000 samples of its result."""
        s = np.concatenate(
            [[0.0], np.cumsum(np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1))]
        )
        path = toppra.SplineInterpolator(s, self.waypoints, bc_type="clamped")
        limits = [
            constraint.JointVelocityConstraint(np.stack([-self.vmax, self.vmax], axis=1)),
            constraint.JointAccelerationConstraint(np.stack([-self.amax, self.amax], axis=1)),
        ]
        solver = algorithm.TOPPRA(limits, path, parametrizer="ParametrizeConstAccel")
        result = solver.compute_trajectory()
        t = np.linspace(0.0, result.duration, 2000)
        return float(
            max((np.abs(result(t, 1)) / self.vmax).max(), (np.abs(result(t, 2)) / self.amax).max())
        )

    track_toppra_peak_over_limits.unit = "x"  # type: ignore[attr-defined]

    def track_duration_jerk_limited(self, name: str) -> float:
        """With jmax = 10 amax (the acceleration limit reached in 0.1 s)."""
        return ck.via_moves(self.waypoints, vmax=self.vmax, amax=self.amax, jmax=self.jmax).duration

    track_duration_jerk_limited.unit = "s"  # type: ignore[attr-defined]

    def track_duration_cycloids_stopping(self, name: str) -> float:
        durations = ck.min_duration(self.waypoints[:-1], self.waypoints[1:], self.vmax, self.amax)
        return float(sum(max(1, math.ceil(float(T) / PERIOD - 1e-9)) * PERIOD for T in durations))

    track_duration_cycloids_stopping.unit = "s"  # type: ignore[attr-defined]

    def teardown(self, name: str) -> None:
        _limits_met(
            ck.via_moves(self.waypoints, vmax=self.vmax, amax=self.amax), self.vmax, self.amax
        )
        jerky = ck.via_moves(self.waypoints, vmax=self.vmax, amax=self.amax, jmax=self.jmax)
        _limits_met(jerky, self.vmax, self.amax)
        if (np.abs(np.diff(jerky.ddq, axis=0)) > self.jmax * PERIOD * (1 + 1e-9)).any():
            raise AssertionError("a sampled jerk is past jmax")


class ViaManyTinySteps:
    """Issue 24 rel 9: K waypoints 1 mrad apart on a line (minutes before, then an error)."""

    params = [1000, 4000]
    param_names = ["waypoints"]

    def setup(self, count: int) -> None:
        self.waypoints = np.cumsum(np.full((count, 4), 1e-3), 0)

    def time_cukekin(self, count: int) -> None:
        ck.via_moves(self.waypoints, vmax=1.0, amax=1.0)

    def track_duration_cukekin(self, count: int) -> float:
        return ck.via_moves(self.waypoints, vmax=1.0, amax=1.0).duration

    track_duration_cukekin.unit = "s"  # type: ignore[attr-defined]

    def teardown(self, count: int) -> None:
        _limits_met(ck.via_moves(self.waypoints, vmax=1.0, amax=1.0), np.ones(4), np.ones(4))


class LineTimeOptimal:
    """line_move of the cucumber arm: cycloid, time-optimal, TOPP-RA along the same joints."""

    params = ["short", "long"]
    param_names = ["line"]

    def setup(self, line: str) -> None:
        self.arm = ck.CucumberArm()
        start, self.goal = (
            ([0.60, 0.0, 0.60], np.array([0.70, 0.20, 0.67]))
            if line == "long"
            else ([0.60, 0.20, 0.67], np.array([0.68, 0.14, 0.72]))
        )
        self.q_start = np.array(self.arm.ik(start).q)
        self.vmax, self.amax = (
            np.array(self.arm.velocity_limit),
            np.array(self.arm.acceleration_limit),
        )
        fine = np.linspace(0.0, 1.0, 201)
        p0 = np.array(self.arm.fk(self.q_start)[:3, 3])
        joints = np.array(self.arm.ik(p0 + fine[:, None] * (self.goal - p0), q_near=self.q_start).q)
        self.path = toppra.SplineInterpolator(fine, joints)

    def _move(self, law: ck.TimeLaw) -> ck.Trajectory:
        return ck.line_move(self.arm, self.q_start, self.goal, law=law)

    def time_cukekin(self, line: str) -> None:
        self._move("time-optimal")

    def time_toppra(self, line: str) -> None:
        _toppra(self.path, self.vmax, self.amax)

    def track_duration_cycloid(self, line: str) -> float:
        return self._move("cycloid").duration

    track_duration_cycloid.unit = "s"  # type: ignore[attr-defined]

    def track_duration_time_optimal(self, line: str) -> float:
        return self._move("time-optimal").duration

    track_duration_time_optimal.unit = "s"  # type: ignore[attr-defined]

    def track_duration_toppra(self, line: str) -> float:
        return _toppra(self.path, self.vmax, self.amax)

    track_duration_toppra.unit = "s"  # type: ignore[attr-defined]

    def track_ratio_to_toppra(self, line: str) -> float:
        return self.track_duration_time_optimal(line) / self.track_duration_toppra(line)

    track_ratio_to_toppra.unit = "x"  # type: ignore[attr-defined]

    def track_ratio_cycloid_to_toppra(self, line: str) -> float:
        return self.track_duration_cycloid(line) / self.track_duration_toppra(line)

    track_ratio_cycloid_to_toppra.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, line: str) -> None:
        move = self._move("time-optimal")
        _limits_met(move, self.vmax, self.amax)
        assert move.positions is not None
        tool = self.arm.fk(move.q)[:, :3, 3]
        if np.linalg.norm(tool - move.positions, axis=-1).max() > 1e-9:
            raise AssertionError("the tool left the line by more than 1e-9 m")


VMAX = np.array([1.0, 0.8, 1.2, 1.5])
AMAX = np.array([2.0, 1.5, 3.0, 4.0])
JMAX = np.array([10.0, 8.0, 20.0, 30.0])
STATES = {  # (q, dq, ddq, goal)
    "moving": (
        [0.0, 0.5, -0.8, 0.1],
        [0.6, -0.3, 0.5, 0.0],
        [1.0, 0.5, -1.5, 2.0],
        [0.8, 0.9, -0.3, -0.4],
    ),
    "braking": (
        [0.0, 0.5, -0.8, 0.1],
        [0.9, 0.7, -1.0, 1.2],
        [-1.5, -1.0, 2.0, -3.0],
        [0.3, 0.7, -1.0, 0.5],
    ),
    "reversing": (
        [0.0, 0.5, -0.8, 0.1],
        [0.8, 0.6, 1.0, -1.0],
        [0.5, 0.5, 0.5, -0.5],
        [-0.5, 0.2, -1.2, 0.6],
    ),
}


def ruckig_duration(q: list[float], dq: list[float], ddq: list[float], goal: list[float]) -> float:
    """Ruckig's time-synchronised duration to rest at ``goal`` [s]."""
    inp = ruckig.InputParameter(4)
    inp.current_position, inp.current_velocity, inp.current_acceleration = q, dq, ddq
    inp.target_position = goal
    inp.target_velocity = inp.target_acceleration = [0.0] * 4
    inp.max_velocity, inp.max_acceleration = VMAX.tolist(), AMAX.tolist()
    inp.max_jerk = JMAX.tolist()
    trajectory = ruckig.Trajectory(4)
    ruckig.Ruckig(4).calculate(inp, trajectory)
    return float(trajectory.duration)


class RetargetRuckig:
    """retarget against Ruckig from the same moving state, same limits."""

    params = sorted(STATES)
    param_names = ["state"]

    def setup(self, state: str) -> None:
        self.state = STATES[state]

    def _move(self) -> ck.Trajectory:
        q, dq, ddq, goal = self.state
        return ck.retarget(q, dq, ddq, goal, vmax=VMAX, amax=AMAX, jmax=JMAX)

    def time_cukekin(self, state: str) -> None:
        self._move()

    def time_core(self, state: str) -> None:
        """The compiled kernel alone (what retarget calls after validating)."""
        q, dq, ddq, goal = (np.array(x) for x in self.state)
        a_eff = np.minimum(AMAX, np.abs(ddq) + 2.0 * np.sqrt(JMAX * VMAX))
        stop_profiles(q, dq, ddq, goal, VMAX, a_eff, JMAX, PERIOD, 1e7)

    def time_ruckig(self, state: str) -> None:
        ruckig_duration(*self.state)

    def track_duration_cukekin(self, state: str) -> float:
        return self._move().duration

    track_duration_cukekin.unit = "s"  # type: ignore[attr-defined]

    def track_duration_ruckig_on_clock(self, state: str) -> float:
        return math.ceil(ruckig_duration(*self.state) / PERIOD - 1e-9) * PERIOD

    track_duration_ruckig_on_clock.unit = "s"  # type: ignore[attr-defined]

    def track_ratio_to_ruckig(self, state: str) -> float:
        return self.track_duration_cukekin(state) / self.track_duration_ruckig_on_clock(state)

    track_ratio_to_ruckig.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, state: str) -> None:
        move = self._move()
        _limits_met(move, VMAX, AMAX)
        if (np.abs(np.diff(move.ddq, axis=0)) > JMAX * PERIOD * (1 + 1e-9)).any():
            raise AssertionError("a sampled jerk is past jmax")


class HarvestCycleLaws:
    """The demo's harvest cycle under the cycloid and the time-optimal law."""

    params = ["cycloid", "time-optimal", "time-optimal+jerk"]
    param_names = ["law"]

    def setup(self, law: str) -> None:
        from cukekin.app._demo_cycle import demo_waypoints

        self.arm = ck.CucumberArm()
        self.waypoints = demo_waypoints()
        self.law: ck.TimeLaw = "cycloid" if law == "cycloid" else "time-optimal"
        self.jmax = 10.0 * np.array(self.arm.acceleration_limit) if law.endswith("jerk") else None

    def _cycle(self) -> ck.HarvestCycle:
        return ck.plan_cycle(self.arm, self.waypoints, law=self.law, jmax=self.jmax)

    def time_plan_cycle(self, law: str) -> None:
        self._cycle()

    def track_cycle_time(self, law: str) -> float:
        return self._cycle().duration

    track_cycle_time.unit = "s"  # type: ignore[attr-defined]
