"""Via-moves: through every waypoint, at rest only at the ends, time-optimal within limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cukekin as ck
from tests.robots import robot_arm

PERIOD = 0.01
WAYPOINTS = hnp.arrays(
    np.float64,
    st.tuples(st.integers(2, 7), st.integers(1, 6)),
    elements=st.floats(-1.5, 1.5),
)


def _stop_at_every_point(waypoints: np.ndarray, vmax: float, amax: float) -> float:
    """The cycle time of cycloids at rest at every waypoint, each on whole periods."""
    durations = ck.min_duration(waypoints[:-1], waypoints[1:], vmax, amax)
    return float(sum(max(1, math.ceil(float(T) / PERIOD - 1e-9)) * PERIOD for T in durations))


def _at(move: ck.Trajectory, times: np.ndarray) -> np.ndarray:
    """q at ``times`` from the sample before each, by its q, dq and ddq (Taylor)."""
    k = np.minimum((times / PERIOD + 1e-9).astype(int), move.n_samples - 1)
    tau = (times - move.t[k])[:, None]
    return np.asarray(move.q[k] + move.dq[k] * tau + 0.5 * move.ddq[k] * tau**2)


def _within(
    move: ck.Trajectory,
    vmax: float | np.ndarray,
    amax: float | np.ndarray,
    jmax: float | None = None,
) -> None:
    """Limits at every sample and in every finite difference of the samples."""
    slack = 1 + 1e-9
    assert ck.check_limits(move, vmax=vmax, amax=amax).ok
    assert (np.abs(np.diff(move.q, axis=0)) <= vmax * PERIOD * slack).all()
    assert (np.abs(np.diff(move.dq, axis=0)) <= amax * PERIOD * slack).all()
    assert (np.abs(np.diff(move.q, 2, axis=0)) <= amax * PERIOD**2 * (1 + 1e-6)).all()
    if jmax is not None:
        assert (np.abs(np.diff(move.ddq, axis=0)) <= jmax * PERIOD * slack).all()


@settings(max_examples=40, deadline=None)
@given(WAYPOINTS, st.floats(0.2, 2.0), st.floats(0.5, 4.0))
def test_through_the_waypoints_continuous_within_limits(
    waypoints: np.ndarray, vmax: float, amax: float
) -> None:
    move = ck.via_moves(waypoints, vmax=vmax, amax=amax)
    steps = np.abs(np.diff(waypoints, axis=0)).max(axis=1)
    distinct = waypoints[np.concatenate([[True], steps > 1e-9])]
    distinct[-1] = waypoints[-1]
    assert move.waypoint_times is not None
    if distinct.shape[0] >= 2:
        assert move.waypoint_times.shape == (distinct.shape[0],)
        assert (np.diff(move.waypoint_times) > 0).all()
        # passed: a jump of the acceleration (2 amax at most) within half a period
        gap = np.abs(_at(move, move.waypoint_times) - distinct).max()
        assert gap <= amax * PERIOD**2 + 1e-9
    np.testing.assert_array_equal(move.q[[0, -1]], waypoints[[0, -1]])
    np.testing.assert_array_equal(move.dq[[0, -1]], 0.0)
    np.testing.assert_array_equal(move.ddq[[0, -1]], 0.0)
    _within(move, vmax, amax)
    # the velocities are the derivative of the samples
    if move.n_samples > 4:
        fd = np.gradient(move.q, move.t, axis=0)
        assert np.abs(fd - move.dq).max() <= 0.02 * vmax + amax * PERIOD + 1e-12


@settings(max_examples=15, deadline=None)
@given(WAYPOINTS, st.floats(0.2, 2.0), st.floats(0.5, 4.0), st.floats(2.0, 40.0))
def test_a_jerk_limit_holds_at_every_sample(
    waypoints: np.ndarray, vmax: float, amax: float, jmax: float
) -> None:
    move = ck.via_moves(waypoints, vmax=vmax, amax=amax, jmax=jmax)
    _within(move, vmax, amax, jmax)
    free = ck.via_moves(waypoints, vmax=vmax, amax=amax)
    assert move.duration >= free.duration - 1e-12
    assert move.waypoint_times is not None and free.waypoint_times is not None
    assert move.waypoint_times.shape == free.waypoint_times.shape
    np.testing.assert_array_equal(move.q[[0, -1]], waypoints[[0, -1]])


SWEEP = np.array(
    [
        [0.0, 0.8, -1.2, 0.4],
        [0.2, 0.7, -0.9, 0.2],
        [0.4, 0.6, -0.7, 0.1],
        [0.6, 0.5, -0.6, 0.1],
        [0.8, 0.45, -0.5, 0.05],
    ]
)


def test_no_stop_inside_where_joints_keep_going() -> None:
    move = ck.via_moves(SWEEP, vmax=0.5, amax=1.0)
    assert move.waypoint_times is not None
    inner = np.rint(move.waypoint_times[1:-1] / PERIOD).astype(int)
    assert (np.abs(move.dq[inner, 0]) > 0.1).all()  # the waist never stops
    assert move.duration <= 0.55 * _stop_at_every_point(SWEEP, 0.5, 1.0)


def test_a_joint_that_turns_back_does_not_stop() -> None:
    out_and_back = np.array([[0.0, 0.0], [1.0, 0.5], [0.0, 1.0]])
    move = ck.via_moves(out_and_back, vmax=1.0, amax=2.0)
    assert move.waypoint_times is not None
    np.testing.assert_allclose(_at(move, move.waypoint_times[1:2])[0], [1.0, 0.5], atol=2e-4)
    k = round(move.waypoint_times[1] / PERIOD)
    assert abs(move.dq[k, 1]) > 0.1  # the other joint keeps going through
    assert move.duration < _stop_at_every_point(out_and_back, 1.0, 2.0)


def test_names_and_a_single_segment() -> None:
    move = ck.via_moves([[0.0], [1.0]], vmax=1.0, amax=1.0, joint_names=("lift",))
    assert move.joint_names == ("lift",) and move.q[-1, 0] == 1.0
    # one joint on one segment: the time-optimal bang-bang, 2 sqrt(delta / amax) = 2 s,
    # up to the grid and the clock
    assert 2.0 <= move.duration <= 2.0 * 1.01 + PERIOD
    assert move.peak_acceleration()[0] == pytest.approx(1.0, rel=0.02)


def test_a_standstill_holds_one_period() -> None:
    move = ck.via_moves([[0.3, 0.1], [0.3, 0.1], [0.3, 0.1]], vmax=1.0, amax=1.0)
    np.testing.assert_array_equal(move.t, [0.0, PERIOD])
    np.testing.assert_array_equal(move.q, [[0.3, 0.1], [0.3, 0.1]])


CASES: dict[str, tuple[np.ndarray, float | np.ndarray, float | np.ndarray]] = {
    "sweep": (SWEEP, 0.5, 1.0),
    "reversing": (np.array([[0.0, 0.0], [1.0, 0.5], [0.0, 1.0], [0.8, 0.2]]), 1.0, 2.0),
    "unequal": (SWEEP, np.array([0.3, 0.8, 0.5, 1.2]), np.array([0.6, 2.0, 1.0, 3.0])),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_within_five_percent_of_toppra(name: str) -> None:
    toppra = pytest.importorskip("toppra")
    from toppra import algorithm, constraint

    waypoints, vmax, amax = CASES[name]
    v = np.broadcast_to(np.asarray(vmax, dtype=float), (waypoints.shape[1],))
    a = np.broadcast_to(np.asarray(amax, dtype=float), (waypoints.shape[1],))
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))])
    path = toppra.SplineInterpolator(s, waypoints, bc_type="clamped")
    limits = [
        constraint.JointVelocityConstraint(np.stack([-v, v], axis=1)),
        constraint.JointAccelerationConstraint(np.stack([-a, a], axis=1)),
    ]
    reference = algorithm.TOPPRA(limits, path, parametrizer="ParametrizeConstAccel")
    duration = reference.compute_trajectory().duration
    move = ck.via_moves(waypoints, vmax=v, amax=a)
    assert move.duration <= 1.05 * duration
    _within(move, v, a)


@pytest.mark.parametrize(
    ("kwargs", "argument", "error"),
    [
        ({"waypoints": [[0.0, 1.0]]}, "waypoints", ck.ShapeError),
        ({"waypoints": [0.0, 1.0]}, "waypoints", ck.ShapeError),
        ({"waypoints": [[0.0], [math.nan]]}, "waypoints", ck.NonFiniteError),
        ({"vmax": 0.0}, "vmax", ck.InvalidArgumentError),
        ({"vmax": 1e-320}, "vmax", ck.InvalidArgumentError),
        ({"amax": [1.0, 2.0, 3.0]}, "amax", ck.ShapeError),
        ({"amax": "fast"}, "amax", ck.InvalidArgumentError),
        ({"period": -0.01}, "period", ck.InvalidArgumentError),
        ({"jmax": 0.0}, "jmax", ck.InvalidArgumentError),
        ({"jmax": [1.0, 2.0, 3.0]}, "jmax", ck.ShapeError),
        ({"joint_names": ("a", "a")}, "joint_names", ck.InvalidArgumentError),
    ],
)
def test_errors_name_the_argument(kwargs: dict[str, object], argument: str, error: type) -> None:
    args: dict[str, object] = {"waypoints": [[0.0, 0.0], [1.0, 0.5]], "vmax": 1.0, "amax": 1.0}
    args.update(kwargs)
    waypoints = args.pop("waypoints")
    with pytest.raises(error) as info:
        ck.via_moves(waypoints, **args)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)


def _turning_at_the_waist_limit(arm: ck.CucumberArm) -> np.ndarray:
    w = np.array(
        [[0.0, 0.5, -0.5, 0.0], [1.0, 0.8, -0.3, 0.2], [0.0, 0.3, -0.9, 0.5], [0.5, 0.6, -0.4, 0.1]]
    )
    w[2, 0] = arm.upper[0]  # the waist turns back exactly at its upper limit
    return w


def test_with_the_arm_no_sample_leaves_the_joint_range() -> None:
    arm = ck.CucumberArm()
    w = _turning_at_the_waist_limit(arm)
    smooth = ck.via_moves(w, vmax=arm.velocity_limit, amax=arm.acceleration_limit)
    assert not arm.within_limits(smooth.q).all()  # the spline's overshoot: what the arm= stops
    move = ck.via_moves(w, arm=arm)
    assert arm.within_limits(move.q).all()
    assert ck.check_limits(move, arm).ok
    h = move.t[1] - move.t[0]
    assert (np.abs(np.diff(move.q, axis=0)) <= arm.velocity_limit * h * (1 + 1e-9)).all()
    assert (np.abs(np.diff(move.dq, axis=0)) <= arm.acceleration_limit * h * (1 + 1e-9)).all()
    ticks = np.rint(np.asarray(move.waypoint_times) / h).astype(int)
    np.testing.assert_allclose(move.q[ticks], w, atol=1e-12)  # every waypoint, at rest
    np.testing.assert_array_equal(move.dq[ticks], 0.0)
    assert move.joint_names == arm.joint_names


def test_with_the_arm_the_limits_are_the_arms() -> None:
    arm = ck.CucumberArm()
    w = np.array([[0.0, 0.5, -0.5, 0.0], [0.4, 0.7, -0.6, -0.1], [0.8, 0.5, -0.5, 0.0]])
    given = ck.via_moves(w, vmax=arm.velocity_limit, amax=arm.acceleration_limit)
    taken = ck.via_moves(w, arm=arm)
    np.testing.assert_array_equal(taken.q, given.q)
    assert taken.joint_names == arm.joint_names


def test_a_waypoint_outside_the_arms_range_is_refused() -> None:
    arm = ck.CucumberArm()
    w = np.array([[0.0, 0.5, -0.5, 0.0], [2.0, 0.5, -0.5, 0.0]])
    with pytest.raises(ck.JointLimitError) as info:
        ck.via_moves(w, arm=arm)
    assert "waypoints" in str(info.value) and info.value.joint == "waist"
    with pytest.raises(ck.ShapeError, match="waypoints"):
        ck.via_moves(w[:, :3], arm=arm)
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm"):
        ck.via_moves(w, arm="cucumber")  # type: ignore[arg-type]


def test_without_an_arm_the_limits_are_needed() -> None:
    w = np.array([[0.0, 0.0], [1.0, 1.0]])
    with pytest.raises(ck.InvalidArgumentError, match=r"^vmax.*arm="):
        ck.via_moves(w, amax=1.0)
    with pytest.raises(ck.InvalidArgumentError, match=r"^amax"):
        ck.via_moves(w, vmax=1.0)


def test_many_tiny_steps_are_timed_on_a_feasible_path() -> None:
    # 24 rel 9: 4000 waypoints 1 mrad apart along a straight line took minutes, then raised
    # "none found". Each joint goes 4 rad at 1 rad/s and 1 rad/s^2: 5 s at best.
    waypoints = np.cumsum(np.full((4000, 4), 1e-3), 0)
    move = ck.via_moves(waypoints, vmax=1.0, amax=1.0)
    _within(move, 1.0, 1.0)
    assert 5.0 - 1e-9 <= move.duration <= 5.25
    marks = np.asarray(move.waypoint_times)
    assert marks.shape == (4000,) and (np.diff(marks) > 0.0).all()
    # 2e-5 rad: 1/50 of a step (the Taylor step of _at is coarse where the clamped end speeds up)
    np.testing.assert_allclose(_at(move, marks), waypoints, atol=2e-5)


def test_an_infinite_limit_is_no_limit() -> None:
    w = np.array([[0.0, 0.0], [1.0, 0.5], [1.5, 1.0]])
    no_accel = ck.via_moves(w, vmax=1.0, amax=math.inf)
    assert (np.abs(no_accel.dq) <= 1.0 * (1 + 1e-9)).all()
    assert no_accel.duration < ck.via_moves(w, vmax=1.0, amax=1.0).duration
    no_rate = ck.via_moves(w, vmax=[math.inf, math.inf], amax=1.0)
    assert ck.check_limits(no_rate, vmax=1e9, amax=1.0).ok
    jerk_free = ck.via_moves(w, vmax=1.0, amax=1.0, jmax=math.inf)
    np.testing.assert_array_equal(jerk_free.q, ck.via_moves(w, vmax=1.0, amax=1.0).q)


def test_a_joint_needs_one_finite_rate_limit() -> None:
    w = np.array([[0.0, 0.0], [1.0, 1.0]])
    with pytest.raises(ck.InvalidArgumentError, match=r"^vmax.*finite vmax or amax.*joint 1"):
        ck.via_moves(w, vmax=[1.0, math.inf], amax=[1.0, math.inf])
    with pytest.raises(ck.InvalidArgumentError, match=r"^vmax"):
        ck.via_moves(w, vmax=math.nan, amax=1.0)


def test_a_urdf_arm_without_acceleration_limits() -> None:
    ur = robot_arm("ur5")  # URDF has no acceleration limits: inf, no limit
    assert np.isinf(ur.acceleration_limit).all()
    q0 = np.zeros(ur.n)
    w = np.stack([q0, q0 + 0.3, q0 - 0.2])
    move = ck.via_moves(w, arm=ur)
    assert move.joint_names == ur.joint_names
    assert (np.abs(move.dq) <= ur.velocity_limit * (1 + 1e-9)).all()
    assert ur.within_limits(move.q).all()
    # the accelerations jump (no limit): each waypoint lies within one period's step of the
    # sample at its passage time
    ticks = np.rint(np.asarray(move.waypoint_times) / PERIOD).astype(int)
    assert (np.abs(move.q[ticks] - w) <= ur.velocity_limit * PERIOD).all()


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [({"vmax": 1e-9}, "vmax"), ({"period": 1e-9}, "period"), ({"amax": 1e-12}, "amax")],
)
def test_a_motion_too_long_for_the_clock_names_the_cause(
    kwargs: dict[str, object], argument: str
) -> None:
    args: dict[str, object] = {"vmax": 1.0, "amax": 1.0}
    args.update(kwargs)
    with pytest.raises(ck.InvalidArgumentError, match="periods") as info:
        ck.via_moves([[0.0, 0.0], [1.0, 1.0], [0.5, 2.0]], **args)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)
