"""Straight tool lines: on the line at every sample, within the limits, refused where they leave."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import cukekin as ck

from .conftest import constrained_q

PERIOD = 0.01


def _ur5() -> ck.Arm:
    """A UR5 from its published D-H table (a generic 6-joint arm)."""
    rows = [
        (0.0, math.pi / 2, 0.089159),
        (-0.425, 0.0, 0.0),
        (-0.39225, 0.0, 0.0),
        (0.0, math.pi / 2, 0.10915),
        (0.0, -math.pi / 2, 0.09465),
        (0.0, 0.0, 0.0823),
    ]
    links = tuple(
        ck.DHLink(a=a, alpha=alpha, d=d, name=f"ur{i + 1}", velocity=1.0, acceleration=2.0)
        for i, (a, alpha, d) in enumerate(rows)
    )
    return ck.Arm(ck.DHTable(links), name="ur5")


def _on_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point from the segment a-b [m]."""
    ab = b - a
    s = np.clip((points - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.asarray(np.linalg.norm(points - (a + s[:, None] * ab), axis=-1))


def _line_points(arm: ck.CucumberArm, a: np.ndarray, b: np.ndarray, pitch: float) -> bool:
    """Whether the whole segment is reachable (dense check)."""
    s = np.linspace(0.0, 1.0, 401)[:, None]
    return bool(arm.reachable(a + s * (b - a), pitch=pitch).all())


@settings(max_examples=25)
@given(
    constrained_q(),
    st.floats(-math.pi, math.pi),
    st.floats(-1.0, 1.0),
    st.floats(0.01, 0.12),
)
def test_random_segments_stay_on_the_line_within_the_limits(
    q_start: np.ndarray, heading: float, climb: float, length: float
) -> None:
    arm = ck.CucumberArm()
    p0 = arm.tool_position(q_start)
    direction = np.array([math.cos(heading), math.sin(heading), climb])
    goal = p0 + length * direction / np.linalg.norm(direction)
    assume(_line_points(arm, p0, goal, 0.0))
    solved = arm.ik(np.linspace(p0, goal, 401), q_near=q_start)
    # the start's own branch must carry through (no jump in the dense solution)
    assume(np.abs(np.diff(solved.q, axis=0)).max() < 0.05)
    assume(np.abs(np.sin(solved.q[:, 2])).min() > 0.05)  # away from the stretched elbow
    move = ck.line_move(arm, q_start, goal)
    assert move.positions is not None
    deviation = np.linalg.norm(arm.tool_position(move.q) - move.positions, axis=-1)
    assert deviation.max() <= 1e-9
    assert _on_segment(move.positions, p0, goal).max() <= 1e-12
    np.testing.assert_array_equal(move.q[0], q_start)
    np.testing.assert_array_equal(move.positions[-1], goal)
    np.testing.assert_array_equal(move.dq[[0, -1]], 0.0)
    np.testing.assert_array_equal(move.ddq[[0, -1]], 0.0)
    check = ck.check_limits(move, arm)
    assert check.ok
    # branch continuity: no joint moves faster between samples than its limit allows
    assert (np.abs(np.diff(move.q, axis=0)) <= 0.5 * PERIOD * (1 + 1e-6)).all()
    # the shortest duration: a binding limit is (nearly) met, one period less is refused
    worst = max(check.velocity_ratio.max(), math.sqrt(check.acceleration_ratio.max()))
    assert worst >= 1.0 - 2.0 * PERIOD / move.duration - 1e-6
    if move.duration > 2 * PERIOD:
        shorter = move.duration - 2 * PERIOD
        with pytest.raises(ck.InvalidArgumentError, match=r"^duration"):
            ck.line_move(arm, q_start, goal, duration=shorter)


def test_rates_are_the_derivatives_of_the_samples(arm: ck.CucumberArm) -> None:
    q_start = np.array(arm.ik([0.55, 0.25, 0.60]).q)
    period = 1e-4
    move = ck.line_move(arm, q_start, [0.65, 0.15, 0.68], duration=4.0, period=period)
    dq = np.gradient(move.q, move.t, axis=0)
    ddq = np.gradient(move.dq, move.t, axis=0)
    scale_v, scale_a = np.abs(move.dq).max(), np.abs(move.ddq).max()
    assert np.abs(dq - move.dq)[1:-1].max() <= 1e-6 * scale_v
    assert np.abs(ddq - move.ddq)[1:-1].max() <= 1e-5 * scale_a
    # pitch held: theta2 + theta3 + theta4 stays 0
    assert np.abs(move.q[:, 1:].sum(axis=1)).max() <= 1e-12


def test_on_the_clock_names_and_marks(arm: ck.CucumberArm) -> None:
    q_start = np.array(arm.ik([0.6, 0.2, 0.67]).q)
    move = ck.line_move(arm, q_start, [0.7, 0.2, 0.67], duration=2.234)
    assert move.duration == pytest.approx(2.24) and move.n_samples == 225
    np.testing.assert_allclose(np.diff(move.t), PERIOD, atol=1e-12)
    assert move.joint_names == arm.joint_names and move.units == ("rad",) * 4
    assert move.waypoint_times is not None
    assert move.waypoint_times.tolist() == [0.0, move.t[-1]]


def test_leaving_the_workspace_is_refused_at_the_first_bad_sample(arm: ck.CucumberArm) -> None:
    q_start = np.array(arm.ik([0.6, 0.2, 0.67]).q)
    goal = np.array([1.0, 0.2, 0.67])  # past full stretch
    with pytest.raises(ck.UnreachableTarget) as info:
        ck.line_move(arm, q_start, goal, duration=2.0)
    error = vars(info.value)
    t = np.arange(201) * PERIOD
    s = ck.cycloidal([0.0], [1.0], 2.0, t).q[:, 0]
    points = arm.tool_position(q_start) + s[:, None] * (goal - arm.tool_position(q_start))
    expected = int(np.argmax(~arm.reachable(points)))
    assert error["sample"] == expected and error["time"] == pytest.approx(expected * PERIOD)
    assert "annulus" in info.value.reason and f"sample {expected}" in str(info.value)
    # without a duration: the crossing point along the segment, bisected
    with pytest.raises(ck.UnreachableTarget) as info:
        ck.line_move(arm, q_start, goal)
    fraction = vars(info.value)["fraction"]
    assert vars(info.value)["sample"] is None
    p0 = arm.tool_position(q_start)
    assert arm.reachable(p0 + (fraction - 1e-9) * (goal - p0))
    assert not arm.reachable(p0 + fraction * (goal - p0))


@settings(max_examples=25)
@given(constrained_q(), st.floats(-math.pi, math.pi), st.floats(-0.5, 0.5), st.floats(1.0, 6.0))
def test_lines_out_of_the_workspace_are_refused_at_the_right_sample(
    q_start: np.ndarray, heading: float, climb: float, duration: float
) -> None:
    arm = ck.CucumberArm()
    p0 = arm.tool_position(q_start)
    direction = np.array([math.cos(heading), math.sin(heading), climb])
    goal = p0 + 2.0 * direction / np.linalg.norm(direction)  # 2 m: always leaves
    ticks = math.ceil(duration / PERIOD - 1e-9)
    t = np.arange(ticks + 1) * PERIOD
    s = ck.cycloidal([0.0], [1.0], ticks * PERIOD, t).q[:, 0]
    points = p0 + s[:, None] * (goal - p0)
    solved = arm.ik(points, q_near=q_start)
    expected = int(np.argmax(~solved.ok))
    # the dense solution up to there stays on the start's branch, away from singularities
    assume(expected > 1 and np.abs(np.diff(solved.q[:expected], axis=0)).max() < 0.2)
    assume(np.abs(np.sin(solved.q[:expected, 2])).min() > 1e-6)
    assume(np.hypot(*points[:expected, :2].T).min() > 1e-6)
    with pytest.raises(ck.UnreachableTarget) as info:
        ck.line_move(arm, q_start, goal, duration=duration)
    assert vars(info.value)["sample"] == expected
    np.testing.assert_array_equal(info.value.target, points[expected])


def test_a_zero_length_line_is_a_standstill(arm: ck.CucumberArm) -> None:
    q_start = np.array(arm.ik([0.6, 0.2, 0.67]).q)
    move = ck.line_move(arm, q_start, arm.tool_position(q_start))
    np.testing.assert_array_equal(move.q, np.broadcast_to(q_start, move.q.shape))
    np.testing.assert_array_equal(move.dq, 0.0)


def test_a_joint_limit_on_the_way_is_refused(arm: ck.CucumberArm) -> None:
    q_start = np.array(arm.ik([0.6, 0.2, 0.67]).q)
    with pytest.raises(ck.UnreachableTarget) as info:
        ck.line_move(arm, q_start, [0.0, -0.6, 0.67], duration=5.0)
    assert info.value.joint == "shoulder" and vars(info.value)["sample"] > 0


def test_any_arm_numerical_ik() -> None:
    ur5 = _ur5()
    q_start = np.array([0.3, -1.2, 1.4, -1.6, -1.5, 0.2])
    p0 = ur5.fk(q_start)[:3, 3]
    move = ck.line_move(ur5, q_start, p0 + np.array([0.05, -0.03, 0.04]))
    assert move.positions is not None
    tool = ur5.fk(move.q)
    assert np.linalg.norm(tool[:, :3, 3] - move.positions, axis=-1).max() <= 1e-9
    # six joints: the tool orientation is held
    np.testing.assert_allclose(
        tool[:, :3, :3], np.broadcast_to(tool[0, :3, :3], tool[:, :3, :3].shape), atol=1e-9
    )
    assert ck.check_limits(move, ur5).ok
    assert move.joint_names == ur5.joint_names
    # out of its reach (about 1 m): refused at the first sample the numerical IK cannot solve
    far = p0 + np.array([2.0, 0.0, 0.0])
    with pytest.raises(ck.UnreachableTarget, match="numerical IK") as info:
        ck.line_move(ur5, q_start, far, duration=3.0)
    sample = vars(info.value)["sample"]
    assert 0 < sample < 300
    assert np.linalg.norm(np.array(info.value.target) - p0) > 0.2
    with pytest.raises(ck.InvalidArgumentError, match=r"^pitch"):
        ck.line_move(ur5, q_start, far, pitch=0.1)


@pytest.mark.parametrize(
    ("kwargs", "argument", "error"),
    [
        ({"goal": [0.7, 0.2]}, "goal", ck.ShapeError),
        ({"goal": [0.7, math.nan, 0.67]}, "goal", ck.NonFiniteError),
        ({"q_start": [0.0, 1.0]}, "q_start", ck.ShapeError),
        ({"duration": 0.0}, "duration", ck.InvalidArgumentError),
        ({"duration": 0.1}, "duration", ck.InvalidArgumentError),
        ({"vmax": -1.0}, "vmax", ck.InvalidArgumentError),
        ({"vmax": 1e-320}, "vmax", ck.InvalidArgumentError),
        ({"amax": math.inf, "vmax": math.inf}, "amax", ck.InvalidArgumentError),
        ({"amax": [1.0, 1.0]}, "amax", ck.InvalidArgumentError),
        ({"period": 0.0}, "period", ck.InvalidArgumentError),
        ({"pitch": 0.3}, "pitch", ck.InvalidArgumentError),
        ({"pitch": "0"}, "pitch", ck.InvalidArgumentError),
        ({"arm": "cucumber"}, "arm", ck.InvalidArgumentError),
    ],
)
def test_errors_name_the_argument(kwargs: dict[str, object], argument: str, error: type) -> None:
    arm = ck.CucumberArm()
    args: dict[str, object] = {
        "arm": arm,
        "q_start": np.array(arm.ik([0.6, 0.2, 0.67]).q),
        "goal": [0.7, 0.2, 0.67],
    }
    args.update(kwargs)
    arm_arg, q_arg, goal_arg = args.pop("arm"), args.pop("q_start"), args.pop("goal")
    with pytest.raises(error) as info:
        ck.line_move(arm_arg, q_arg, goal_arg, **args)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)


def test_start_outside_the_limits(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.JointLimitError) as info:
        ck.line_move(arm, [0.0, -0.1, -0.5, 0.6], [0.7, 0.2, 0.67])
    assert info.value.joint == "shoulder"


@pytest.mark.parametrize("jmax", [None, 5.0])
def test_the_time_optimal_law_stays_on_the_line_within_limits(
    arm: ck.CucumberArm, jmax: float | None
) -> None:
    q_start = np.array(arm.ik([0.60, 0.0, 0.60]).q)
    goal = np.array([0.70, 0.20, 0.67])
    cycloid = ck.line_move(arm, q_start, goal)
    move = ck.line_move(arm, q_start, goal, law="time-optimal", jmax=jmax)
    assert move.duration < 0.8 * cycloid.duration
    tool = arm.fk(move.q)[:, :3, 3]
    a = np.array(arm.fk(q_start)[:3, 3])
    assert _on_segment(tool, a, goal).max() <= 1e-9
    assert move.positions is not None
    assert np.abs(tool - move.positions).max() <= 1e-9
    np.testing.assert_array_equal(move.q[0], q_start)
    np.testing.assert_allclose(tool[-1], goal, atol=1e-9)
    np.testing.assert_array_equal(move.dq[[0, -1]], 0.0)
    v, acc = arm.velocity_limit, arm.acceleration_limit
    assert ck.check_limits(move, arm).ok
    assert (np.abs(np.diff(move.q, axis=0)) <= v * PERIOD * (1 + 1e-9)).all()
    assert (np.abs(np.diff(move.dq, axis=0)) <= acc * PERIOD * (1 + 1e-9)).all()
    if jmax is not None:
        assert (np.abs(np.diff(move.ddq, axis=0)) <= jmax * PERIOD * (1 + 1e-9)).all()


def test_the_time_optimal_law_within_five_percent_of_toppra(arm: ck.CucumberArm) -> None:
    toppra = pytest.importorskip("toppra")
    from toppra import algorithm, constraint

    q_start = np.array(arm.ik([0.60, 0.0, 0.60]).q)
    goal = np.array([0.70, 0.20, 0.67])
    s = np.linspace(0.0, 1.0, 201)
    p0 = np.array(arm.fk(q_start)[:3, 3])
    joints = np.array(arm.ik(p0 + s[:, None] * (goal - p0), q_near=q_start).q)
    v, a = np.array(arm.velocity_limit), np.array(arm.acceleration_limit)
    limits = [
        constraint.JointVelocityConstraint(np.stack([-v, v], axis=1)),
        constraint.JointAccelerationConstraint(np.stack([-a, a], axis=1)),
    ]
    path = toppra.SplineInterpolator(s, joints)
    reference = algorithm.TOPPRA(limits, path, parametrizer="ParametrizeConstAccel")
    duration = reference.compute_trajectory().duration
    move = ck.line_move(arm, q_start, goal, law="time-optimal")
    assert move.duration <= 1.05 * duration


def test_the_time_law_is_checked(arm: ck.CucumberArm) -> None:
    q_start = np.array(arm.ik([0.60, 0.0, 0.60]).q)
    for kwargs, argument in (
        ({"law": "quick"}, "law"),
        ({"law": "time-optimal", "duration": 2.0}, "duration"),
        ({"law": "time-optimal", "jmax": -1.0}, "jmax"),
    ):
        with pytest.raises(ck.InvalidArgumentError) as info:
            ck.line_move(arm, q_start, [0.70, 0.20, 0.67], **kwargs)
        assert str(info.value).startswith(argument)


def test_a_checked_line_names_where_it_collides(arm: ck.CucumberArm) -> None:
    q0 = np.array([0.0, 0.6, -0.9, 0.3])
    start = arm.fk(q0)[:3, 3]
    goal = start + np.array([0.0, 0.0, -0.1])
    scene = ck.Scene()
    scene.add_sphere(start + np.array([0.0, 0.0, -0.06]), 0.01, name="leaf")
    checker = ck.CollisionChecker(arm, scene)
    with pytest.raises(ck.PlanningFailed, match="line collides at sample") as info:
        ck.line_move(arm, q0, goal, checker=checker, pitch=float(q0[1:].sum()))
    assert info.value.pair is not None and info.value.pair[1] == "leaf"
    free = ck.line_move(arm, q0, goal, pitch=float(q0[1:].sum()), checker=checker.without("leaf"))
    assert free.n_samples > 2
    with pytest.raises(ck.InvalidArgumentError, match="checker"):
        ck.line_move(arm, q0, goal, checker=ck.CollisionChecker(ck.CucumberArm(), scene))


# Infinite limits mean none (issue 25.1, 24 rel 15) and pose goals (issue 25.5).


@pytest.fixture(scope="module")
def ur5_urdf() -> ck.Arm:
    from tests.robots import robot_arm

    return robot_arm("ur5")


UR5_Q = np.array([0.3, -1.2, 1.4, -1.6, -1.5, 0.2])


def test_a_urdf_arm_without_acceleration_limits_moves(ur5_urdf: ck.Arm) -> None:
    assert not np.isfinite(ur5_urdf.acceleration_limit).any()
    p0 = ur5_urdf.fk(UR5_Q)[:3, 3]
    goal = p0 + np.array([0.05, -0.03, 0.04])
    move = ck.line_move(ur5_urdf, UR5_Q, goal, duration=2.0)
    assert move.duration == pytest.approx(2.0)
    assert ck.check_limits(move, ur5_urdf).ok
    check = ck.check_limits(move, ur5_urdf)
    assert (check.acceleration_ratio == 0.0).all() and (check.velocity_ratio < 1.0).all()
    shortest = ck.line_move(ur5_urdf, UR5_Q, goal)  # timed by the finite vmax alone
    assert shortest.duration < 2.0 and ck.check_limits(shortest, ur5_urdf).ok
    tool = ur5_urdf.fk(shortest.q)[:, :3, 3]
    assert _on_segment(tool, p0, goal).max() <= 1e-9


def test_where_a_finite_limit_is_needed_the_error_names_the_keyword(ur5_urdf: ck.Arm) -> None:
    goal = ur5_urdf.fk(UR5_Q)[:3, 3] + np.array([0.05, 0.0, 0.0])
    with pytest.raises(ck.InvalidArgumentError, match=r"^amax: .*shortest duration.*amax="):
        ck.line_move(ur5_urdf, UR5_Q, goal, vmax=math.inf)
    with pytest.raises(ck.InvalidArgumentError, match=r"^amax: .*time-optimal.*amax="):
        ck.line_move(ur5_urdf, UR5_Q, goal, law="time-optimal")
    move = ck.line_move(ur5_urdf, UR5_Q, goal, law="time-optimal", amax=3.0)
    assert ck.check_limits(move, ur5_urdf, amax=3.0, rtol=1e-6).ok
    with pytest.raises(ck.InvalidArgumentError, match=r"^vmax: .*not NaN"):
        ck.line_move(ur5_urdf, UR5_Q, goal, vmax=math.nan, duration=2.0)


def _angle(r: np.ndarray) -> np.ndarray:
    """Rotation angles of a batch of rotation matrices [rad] (atan2 form, exact near 0)."""
    skew = np.stack([r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0]], axis=-1)
    skew = np.concatenate([skew, (r[..., 1, 0] - r[..., 0, 1])[..., None]], axis=-1)
    trace = np.trace(r, axis1=-2, axis2=-1)
    return np.asarray(np.arctan2(np.linalg.norm(skew, axis=-1), trace - 1.0))


@pytest.mark.parametrize("kind", ["se3", "matrix"])
def test_a_pose_goal_turns_on_so3_with_the_tool_on_the_segment(ur5_urdf: ck.Arm, kind: str) -> None:
    import pinocchio as pin

    start = ur5_urdf.fk(UR5_Q)
    turn = pin.exp3(np.array([0.3, -0.2, 0.25]))
    goal = np.eye(4)
    goal[:3, :3] = start[:3, :3] @ turn
    goal[:3, 3] = start[:3, 3] + np.array([0.06, 0.04, -0.03])
    target = pin.SE3(goal[:3, :3], goal[:3, 3]) if kind == "se3" else goal
    move = ck.line_move(ur5_urdf, UR5_Q, target, duration=3.0)
    tool = ur5_urdf.fk(move.q)
    assert _on_segment(tool[:, :3, 3], start[:3, 3], goal[:3, 3]).max() <= 1e-9
    np.testing.assert_allclose(tool[-1], goal, atol=1e-9)
    # On the geodesic: R0^T R(t) turns about the fixed axis by s(t) times the whole angle.
    assert move.positions is not None
    s = (move.positions - start[:3, 3]) @ (goal[:3, 3] - start[:3, 3])
    s /= np.sum((goal[:3, 3] - start[:3, 3]) ** 2)
    relative = np.swapaxes(tool[:, :3, :3], -1, -2) @ tool[0, :3, :3]
    expected = np.array([pin.exp3(si * pin.log3(turn)) for si in s])
    assert np.abs(np.swapaxes(relative, -1, -2) - expected).max() <= 1e-9
    assert _angle(turn) == pytest.approx(float(_angle(tool[-1, :3, :3].T @ start[:3, :3])))
    assert ck.check_limits(move, ur5_urdf).ok


def test_a_pose_goal_needs_six_joints(arm: ck.CucumberArm) -> None:
    q = np.array(arm.ik([0.6, 0.2, 0.67]).q)
    goal = arm.fk(q)
    with pytest.raises(ck.InvalidArgumentError, match=r"^goal: .*6 or more"):
        ck.line_move(arm, q, goal)
    bad = np.eye(4)
    bad[:3, :3] *= 2.0
    with pytest.raises(ck.InvalidArgumentError, match=r"^goal: .*proper rotation"):
        ck.line_move(_ur5(), np.zeros(6), bad)


@pytest.mark.parametrize(("duration", "period"), [(0.01, 0.01), (1e-9, 0.01), (1.0, 1.0)])
def test_a_duration_the_clock_cannot_see_is_held_to_the_laws_peaks(
    duration: float, period: float
) -> None:
    # One period's move has dq = ddq = 0 at both its samples: it once passed as a 45 rad/s step.
    arm = ck.CucumberArm()
    q0 = np.array([0.0, 0.6, -0.9, 0.3])
    goal = np.asarray(arm.tool_position(q0)) + np.array([0.05, 0.05, -0.05])
    shortest = ck.line_move(arm, q0, goal).duration
    with pytest.raises(ck.InvalidArgumentError, match=r"^duration: expected at least"):
        ck.line_move(arm, q0, goal, duration=duration, period=period)
    move = ck.line_move(arm, q0, goal, duration=shortest)
    assert ck.check_limits(move, arm).ok


@pytest.mark.parametrize("answer", ["raise", "shape", "ragged"])
def test_the_cores_ik_callback_errors_come_back_as_ours_or_themselves(
    arm: ck.CucumberArm, monkeypatch: pytest.MonkeyPatch, answer: str
) -> None:
    """The time-optimal law asks the line's IK from the core: a bad answer leaked its ValueError."""
    from cukekin.motion import _line, _line_path

    real, calls = _line_path.path, []

    def patched(*args: object) -> object:  # the grid's call is real, the core's are not
        calls.append(answer)
        q, q_s, q_ss, first, why = real(*args)  # type: ignore[arg-type]
        if len(calls) == 1:
            return q, q_s, q_ss, first, why
        if answer == "raise":
            raise ValueError("the patched IK's own error")
        if answer == "shape":
            return q[:, :2], q_s, q_ss, first, why
        return q, [[0.0], [0.0, 1.0]], q_ss, first, why

    monkeypatch.setattr(_line, "path", patched)
    start, end = arm.ik([0.60, 0.0, 0.60]).q, [0.70, 0.20, 0.67]
    if answer == "raise":
        with pytest.raises(ValueError, match="the patched IK's own error") as info:
            ck.line_move(arm, start, end, law="time-optimal")
        assert not isinstance(info.value, ck.CukekinError)
    else:
        with pytest.raises(ck.CukekinError, match=r"^arm: ") as error:
            ck.line_move(arm, start, end, law="time-optimal")
        assert "_core.motion" not in str(error.value)
    assert len(calls) >= 2
