"""The harvest cycle: waypoints at rest, continuous q and dq, limits met."""

from __future__ import annotations

import math

import numpy as np
import pytest

import cukekin as ck

HOME = (0.0, 0.8, -1.2, 0.4)


def _cycle(arm: ck.CucumberArm) -> ck.HarvestCycle:
    return ck.plan_cycle(
        arm,
        [
            ck.Waypoint("home", q=HOME),
            ck.Waypoint("pre-grasp", position=(0.60, 0.20, 0.67)),
            ck.Waypoint("grasp", position=(0.70, 0.20, 0.67)),
            ck.Waypoint("cut", position=(0.70, 0.20, 0.67), duration=0.5),
            ck.Waypoint("retreat", position=(0.60, 0.20, 0.67)),
            ck.Waypoint("drop", q=(-1.2, 0.6, -0.9, 0.3)),
            ck.Waypoint("home", q=HOME),
        ],
        vmax=0.5,
        amax=1.0,
    )


def test_waypoints_are_reached_at_rest_on_the_clock(arm: ck.CucumberArm) -> None:
    cycle = _cycle(arm)
    traj = cycle.trajectory
    np.testing.assert_allclose(np.diff(traj.t), 0.01, atol=1e-12)
    for k, when in enumerate(cycle.arrival_times):
        i = round(when / 0.01)
        np.testing.assert_array_equal(traj.q[i], cycle.q_waypoints[k])
        np.testing.assert_array_equal(traj.dq[i], 0.0)
    grasp = cycle.q_waypoints[cycle.names.index("grasp")]
    np.testing.assert_allclose(arm.tool_position(grasp), [0.7, 0.2, 0.67], atol=1e-12)
    assert cycle.sample_index("grasp") == round(cycle.arrival_times[2] / 0.01)


def test_continuity_and_limits(arm: ck.CucumberArm) -> None:
    traj = _cycle(arm).trajectory
    # q and dq continuous: sample-to-sample steps bounded by the limits
    assert np.abs(np.diff(traj.q, axis=0)).max() <= 0.5 * 0.01 * (1 + 1e-9)
    assert np.abs(np.diff(traj.dq, axis=0)).max() <= 1.0 * 0.01 * (1 + 1e-9)
    check = ck.check_limits(traj, vmax=0.5, amax=1.0, lower=arm.dh.lower, upper=arm.dh.upper)
    assert check.ok
    assert check.velocity_ratio.max() == pytest.approx(1.0, abs=1e-3)  # timed by the limits


def test_hold_segment(arm: ck.CucumberArm) -> None:
    cycle = _cycle(arm)
    k = cycle.names.index("cut")
    lo, hi = (round(cycle.arrival_times[i] / 0.01) for i in (k - 1, k))
    assert hi - lo == 50
    np.testing.assert_array_equal(np.ptp(cycle.trajectory.q[lo : hi + 1], axis=0), 0.0)


def test_errors(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.UnreachableTarget):
        ck.plan_cycle(arm, [ck.Waypoint("a", q=HOME), ck.Waypoint("b", position=(2.0, 0, 0))])
    with pytest.raises(ck.JointLimitError) as info:
        ck.plan_cycle(arm, [ck.Waypoint("a", q=HOME), ck.Waypoint("b", q=(0, -0.5, 0, 0))])
    assert info.value.joint == "shoulder"
    with pytest.raises(ck.InvalidArgumentError, match="waypoints"):
        ck.plan_cycle(arm, [ck.Waypoint("a", q=HOME)])
    with pytest.raises(ck.InvalidArgumentError, match="q"):
        ck.Waypoint("a")
    with pytest.raises(ck.InvalidArgumentError, match="q"):
        ck.Waypoint("a", q=HOME, position=(0.5, 0, 0.5))
    with pytest.raises(ck.InvalidArgumentError, match="duration"):
        ck.Waypoint("a", q=HOME, duration=0.0)
    with pytest.raises(ck.InvalidArgumentError, match="vmax"):
        ck.plan_cycle(
            arm, [ck.Waypoint("a", q=HOME), ck.Waypoint("b", q=(0.1, 0.8, -1.2, 0.4))], vmax=-1.0
        )
    with pytest.raises(ck.InvalidArgumentError, match="name"):
        _cycle(arm).sample_index("lunch")
    assert math.isfinite(_cycle(arm).duration)


def test_straight_approach_and_retreat(arm: ck.CucumberArm) -> None:
    fruit = np.array([0.70, 0.20, 0.67])
    cycle = ck.plan_cycle(
        arm,
        [
            ck.Waypoint("home", q=HOME),
            ck.Waypoint("grasp", position=tuple(fruit), approach=0.05),
            ck.Waypoint("cut", position=tuple(fruit), duration=0.5, retreat=0.05),
            ck.Waypoint("home", q=HOME),
        ],
    )
    traj = cycle.trajectory
    tool = ck.check_path(arm, traj).positions
    axis = ck.approach_axis(arm, cycle.q_waypoints[1])
    np.testing.assert_allclose(axis, [*fruit[:2] / np.linalg.norm(fruit[:2]), 0.0], atol=1e-12)
    grasp, cut = cycle.sample_index("grasp"), cycle.sample_index("cut")
    np.testing.assert_array_equal(traj.q[grasp], cycle.q_waypoints[1])
    np.testing.assert_allclose(tool[grasp], fruit, atol=1e-12)
    # the last samples before the grasp: on the line into the fruit along the axis
    stop = grasp - 1
    while np.any(traj.dq[stop] != 0.0):
        stop -= 1
    assert stop < grasp - 10
    along = (tool[stop : grasp + 1] - fruit) @ axis
    off_line = tool[stop : grasp + 1] - fruit - along[:, None] * axis
    assert np.abs(off_line).max() <= 1e-9
    assert along[0] == pytest.approx(-0.05, abs=1e-12) and np.all(np.diff(along) >= -1e-15)
    # and straight back out after the cut
    back = cut + 1
    while np.any(traj.dq[back] != 0.0):
        back += 1
    along = (tool[cut : back + 1] - fruit) @ axis
    assert np.abs(tool[cut : back + 1] - fruit - along[:, None] * axis).max() <= 1e-9
    assert along[-1] == pytest.approx(-0.05, abs=1e-12)
    assert ck.check_limits(traj, arm).ok
    assert traj.waypoint_times is not None
    np.testing.assert_array_equal(traj.waypoint_times, cycle.arrival_times)


def _planar_arm() -> ck.Arm:
    """A generic 3-joint arm: planar shoulder and elbow on a waist."""
    links = (
        ck.DHLink(a=0.0, alpha=math.pi / 2, d=0.3, name="base", velocity=0.8, acceleration=1.5),
        ck.DHLink(a=0.4, alpha=0.0, d=0.0, name="upper", velocity=0.6, acceleration=1.2),
        ck.DHLink(a=0.3, alpha=0.0, d=0.0, name="fore", velocity=0.7, acceleration=1.4),
    )
    return ck.Arm(ck.DHTable(links), name="planar")


def test_any_arm_with_its_own_limits() -> None:
    generic = _planar_arm()
    start = (0.1, 0.6, -1.0)
    target = generic.fk([0.5, 0.3, -0.8])[:3, 3]
    cycle = ck.plan_cycle(
        generic,
        [
            ck.Waypoint("start", q=start),
            ck.Waypoint("reach", position=tuple(target), approach=0.05),
            ck.Waypoint("back", q=start),
        ],
    )
    traj = cycle.trajectory
    assert traj.n_joints == 3 and traj.joint_names == generic.joint_names
    check = ck.check_limits(traj, generic)  # the arm's joint, velocity and acceleration limits
    binding = max(check.velocity_ratio.max(), check.acceleration_ratio.max())
    assert check.ok and binding == pytest.approx(1.0, abs=5e-3)  # timed by the arm's limits
    reach = cycle.sample_index("reach")
    np.testing.assert_allclose(generic.fk(traj.q[reach])[:3, 3], target, atol=1e-9)
    with pytest.raises(ck.InvalidArgumentError, match=r"^pitch"):
        ck.plan_cycle(
            generic,
            [ck.Waypoint("a", q=start), ck.Waypoint("b", position=tuple(target), pitch=0.2)],
        )
    with pytest.raises(ck.ShapeError, match=r"^q"):
        ck.plan_cycle(generic, [ck.Waypoint("a", q=start), ck.Waypoint("b", q=HOME)])


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"vmax": 1e-320}, "vmax"),
        ({"vmax": 0.0}, "vmax"),
        ({"amax": math.nan}, "amax"),
        ({"amax": [1.0, 1.0]}, "amax"),
        ({"period": 1e-320}, "waypoints"),
        ({"period": 0.0}, "period"),
    ],
)
def test_limits_and_period_are_checked(
    arm: ck.CucumberArm, kwargs: dict[str, object], argument: str
) -> None:
    waypoints = [ck.Waypoint("a", q=HOME), ck.Waypoint("b", q=(0.5, 0.8, -1.2, 0.4))]
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.plan_cycle(arm, waypoints, **kwargs)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"name": 3, "q": HOME}, "name"),
        ({"name": "", "q": HOME}, "name"),
        ({"name": "a", "q": "home"}, "q"),
        ({"name": "a", "q": [[0.0, 1.0]]}, "q"),
        ({"name": "a", "q": []}, "q"),
        ({"name": "a", "q": [math.nan]}, "q"),
        ({"name": "a", "position": (0.5, 0.0)}, "position"),
        ({"name": "a", "position": {"x": 1}}, "position"),
        ({"name": "a", "position": (0.5, 0.0, 2**1100)}, "position"),
        ({"name": "a", "q": HOME, "pitch": "0"}, "pitch"),
        ({"name": "a", "q": HOME, "approach": -0.05}, "approach"),
        ({"name": "a", "q": HOME, "retreat": math.inf}, "retreat"),
        ({"name": "a", "q": HOME, "duration": True}, "duration"),
    ],
)
def test_waypoints_refuse_junk(kwargs: dict[str, object], argument: str) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.Waypoint(**kwargs)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)


def test_no_approach_into_the_start(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^waypoints"):
        ck.plan_cycle(arm, [ck.Waypoint("a", q=HOME, approach=0.05), ck.Waypoint("b", q=HOME)])


def test_cycle_validates_and_owns_its_fields() -> None:
    arm = ck.CucumberArm()
    cycle = ck.plan_cycle(
        arm,
        (
            ck.Waypoint("home", q=(0.0, 0.5, -0.5, 0.0)),
            ck.Waypoint("fruit", q=(0.2, 0.5, -0.5, 0.0)),
        ),
    )
    times = np.array(cycle.arrival_times)
    names: list[str] = list(cycle.names)  # a list is taken as the tuple
    copy = ck.HarvestCycle(cycle.trajectory, names, cycle.q_waypoints, times, 0.01)
    times[1] = 99.0
    assert copy.arrival_times[1] == cycle.arrival_times[1] and copy.names == cycle.names
    with pytest.raises(ck.InvalidArgumentError, match=r"^trajectory: "):
        ck.HarvestCycle(np.zeros(3), cycle.names, cycle.q_waypoints, times, 0.01)  # type: ignore[arg-type]
    with pytest.raises(ck.ShapeError, match=r"^arrival_times: "):
        ck.HarvestCycle(cycle.trajectory, cycle.names, cycle.q_waypoints, times[:1], 0.01)
    with pytest.raises(ck.NonFiniteError, match=r"^period: "):
        ck.HarvestCycle(cycle.trajectory, cycle.names, cycle.q_waypoints, times, math.nan)
    with pytest.raises(ck.InvalidArgumentError, match=r"^waypoints: "):
        ck.plan_cycle(arm, None)  # type: ignore[arg-type]


def _laws_cycle(arm: ck.CucumberArm, **kwargs: object) -> ck.HarvestCycle:
    fruit = (0.70, 0.20, 0.67)
    return ck.plan_cycle(
        arm,
        [
            ck.Waypoint("home", q=HOME),
            ck.Waypoint("grasp", position=fruit, approach=0.05),
            ck.Waypoint("cut", position=fruit, duration=0.5, retreat=0.05),
            ck.Waypoint("drop", q=(-1.2, 0.6, -0.9, 0.3)),
            ck.Waypoint("home", q=HOME),
        ],
        **kwargs,  # type: ignore[arg-type]
    )


@pytest.mark.parametrize("jmax", [None, 10.0])
def test_the_time_optimal_law_is_shorter_and_within_the_limits(
    arm: ck.CucumberArm, jmax: float | None
) -> None:
    cycloid = _laws_cycle(arm)
    fastest = _laws_cycle(arm, law="time-optimal", jmax=jmax)
    assert fastest.duration < 0.8 * cycloid.duration
    traj = fastest.trajectory
    assert ck.check_limits(traj, arm).ok
    h, v, a = 0.01, arm.velocity_limit, arm.acceleration_limit
    assert (np.abs(np.diff(traj.q, axis=0)) <= v * h * (1 + 1e-9)).all()
    assert (np.abs(np.diff(traj.dq, axis=0)) <= a * h * (1 + 1e-9)).all()
    if jmax is not None:
        assert (np.abs(np.diff(traj.ddq, axis=0)) <= jmax * h * (1 + 1e-9)).all()
    # the same waypoints, at rest, on their ticks
    np.testing.assert_allclose(fastest.q_waypoints, cycloid.q_waypoints, atol=1e-12)
    for name in ("grasp", "drop"):
        k = fastest.sample_index(name)
        np.testing.assert_array_equal(traj.dq[k], 0.0)
        np.testing.assert_allclose(traj.q[k], fastest.q_waypoints[fastest.names.index(name)])
    # the approach is still a straight line into the fruit
    tool = ck.check_path(arm, traj).positions
    grasp = fastest.sample_index("grasp")
    line = tool[grasp - 20 : grasp + 1]
    ab = line[-1] - line[0]
    off = line - line[0] - np.outer((line - line[0]) @ ab / (ab @ ab), ab)
    assert np.abs(off).max() <= 1e-9
    # a given duration is kept (the cut holds 0.5 s)
    cut = fastest.sample_index("cut")
    assert cut - grasp == 50


def test_a_time_law_is_checked(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        _laws_cycle(arm, law="fast")
    assert str(info.value).startswith("law")
    with pytest.raises(ck.InvalidArgumentError) as info:
        _laws_cycle(arm, jmax=10.0)  # a jerk limit needs the time-optimal law
    assert str(info.value).startswith("jmax")
    with pytest.raises(ck.InvalidArgumentError) as info:
        _laws_cycle(arm, law="time-optimal", jmax=0.0)
    assert str(info.value).startswith("jmax")
    home, far = (
        ck.Waypoint("home", q=HOME),
        ck.Waypoint("far", q=(1.0, 0.8, -1.2, 0.4), duration=0.1),
    )
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.plan_cycle(arm, [home, far], law="time-optimal")
    assert str(info.value).startswith("duration")


ROW_HOME = (-1.5, 1.5, -1.5, 1.5)


def _row_cycle(
    arm: ck.CucumberArm, checker: ck.CollisionChecker, fruit: str, center: np.ndarray
) -> ck.HarvestCycle:
    position = tuple(float(v) for v in center)
    waypoints = [
        ck.Waypoint("home", q=ROW_HOME),
        ck.Waypoint("grasp", position=position, approach=0.1, touches=(fruit,)),
        ck.Waypoint("cut", position=position, duration=0.5, retreat=0.1, touches=(fruit,)),
        ck.Waypoint("home", q=ROW_HOME),
    ]
    return ck.plan_cycle(arm, waypoints, checker=checker, seed=0)


def test_a_cycle_among_the_plants_stays_clear(arm: ck.CucumberArm) -> None:
    row = ck.plant_row(seed=0)
    checker = ck.CollisionChecker(arm, row.scene)
    cycle = _row_cycle(
        arm, checker, "fruit1_0", row.fruit_centers[row.fruit_names.index("fruit1_0")]
    )
    held = checker.without("fruit1_0")
    report = held.check(cycle.trajectory)
    assert report.ok and report.min_clearance > 0.0
    assert (held.clearance(cycle.trajectory.q) > 0.0).all()
    assert ck.check_limits(cycle.trajectory, arm).ok


def test_a_line_into_another_fruit_is_refused(arm: ck.CucumberArm) -> None:
    # A fruit hanging 5 cm beside the target, where a finger closes (plant_row's own
    # fruit no longer overlap, as fruit2_0 and fruit2_1 of seed 0 once did).
    row = ck.plant_row(seed=0)
    center = row.fruit_centers[row.fruit_names.index("fruit2_0")]
    radial = np.array([center[0], center[1], 0.0]) / np.hypot(center[0], center[1])
    beside = center + 0.05 * np.array([-radial[1], radial[0], 0.0])
    half = np.array([0.0, 0.0, 0.125])
    row.scene.add_capsule(beside - half, beside + half, 0.018, "beside")
    checker = ck.CollisionChecker(arm, row.scene)
    with pytest.raises(ck.PlanningFailed, match="line collides") as info:
        _row_cycle(arm, checker, "fruit2_0", center)
    assert info.value.pair is not None and info.value.pair[1] == "beside"


def test_touches_are_names() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="touches"):
        ck.Waypoint("grasp", q=HOME, touches="fruit")  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="checker"):
        ck.plan_cycle(
            ck.CucumberArm(),
            [ck.Waypoint("a", q=HOME), ck.Waypoint("b", q=HOME)],
            checker=3,  # type: ignore[arg-type]
        )


# A cycle is a trajectory (issue 25.7); errors and results name waypoint and leg (25.4).


def _approach_cycle(arm: ck.CucumberArm, approach: float = 0.05) -> ck.HarvestCycle:
    return ck.plan_cycle(
        arm,
        [
            ck.Waypoint("home", q=HOME),
            ck.Waypoint("grasp", position=(0.70, 0.20, 0.67), approach=approach, retreat=0.05),
            ck.Waypoint("drop", q=(-1.2, 0.6, -0.9, 0.3)),
        ],
    )


def test_a_cycle_is_a_trajectory_with_its_legs(arm: ck.CucumberArm, tmp_path: object) -> None:
    cycle = _approach_cycle(arm)
    assert isinstance(cycle, ck.Trajectory) and cycle.trajectory is cycle
    assert ck.check_limits(cycle, arm).ok and cycle.joint_names == arm.joint_names
    np.testing.assert_array_equal(cycle.waypoint_times, cycle.arrival_times)
    assert [(leg.waypoint, leg.leg) for leg in cycle.legs] == [
        ("grasp", "approach start"),
        ("grasp", "approach"),
        ("grasp", "retreat"),
        ("drop", "joint move"),
    ]
    assert cycle.legs[0].start == 0.0 and cycle.legs[-1].end == pytest.approx(cycle.duration)
    for before, after in zip(cycle.legs, cycle.legs[1:], strict=False):
        assert before.end == after.start and before.start < before.end
    grasp = cycle.legs[1].end
    assert grasp == pytest.approx(cycle.arrival_times[1])
    text = str(cycle)
    assert text.startswith("HarvestCycle of 3 waypoints: ") and "\n" not in text
    assert f"{cycle.n_samples} samples" in text


def test_a_pickled_cycle_is_the_same_and_read_only(arm: ck.CucumberArm) -> None:
    import copy
    import pickle

    cycle = _approach_cycle(arm)
    for other in (pickle.loads(pickle.dumps(cycle)), copy.deepcopy(cycle)):
        assert type(other) is ck.HarvestCycle and other.legs == cycle.legs
        assert other.names == cycle.names and other.period == cycle.period
        for name in ("q", "dq", "q_waypoints", "arrival_times", "waypoint_times"):
            np.testing.assert_array_equal(getattr(other, name), getattr(cycle, name))
            assert not getattr(other, name).flags.writeable


def test_an_unreachable_approach_start_names_waypoint_and_leg(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.UnreachableTarget) as info:
        _approach_cycle(arm, approach=5.0)
    error = info.value
    assert error.waypoint == "grasp" and error.leg == "approach start"  # type: ignore[attr-defined]
    assert str(error).startswith("waypoint 'grasp', approach start: target ")


def test_an_unreachable_waypoint_names_it(arm: ck.CucumberArm) -> None:
    far = [ck.Waypoint("home", q=HOME), ck.Waypoint("moon", position=(5.0, 0.0, 0.5))]
    with pytest.raises(ck.UnreachableTarget, match=r"^waypoint 'moon', waypoint: ") as info:
        ck.plan_cycle(arm, far)
    assert info.value.leg == "waypoint"  # type: ignore[attr-defined]
    short = [ck.Waypoint("home", q=HOME), ck.Waypoint("b", q=(1.0, 0.8, -1.2, 0.4), duration=0.01)]
    with pytest.raises(ck.InvalidArgumentError, match=r"^duration: .*\(waypoint 'b', joint move\)"):
        ck.plan_cycle(arm, short, law="time-optimal")
    outside = [ck.Waypoint("home", q=HOME), ck.Waypoint("c", q=(9.0, 0.8, -1.2, 0.4))]
    with pytest.raises(ck.JointLimitError, match=r"^waypoint 'c', waypoint: ") as limit:
        ck.plan_cycle(arm, outside)
    assert limit.value.waypoint == "c"  # type: ignore[attr-defined]


def test_a_urdf_arm_plans_a_cycle_without_acceleration_limits() -> None:
    from tests.robots import robot_arm

    ur5 = robot_arm("ur5")
    a, b = (0.3, -1.2, 1.4, -1.6, -1.5, 0.2), (0.6, -1.0, 1.2, -1.5, -1.4, 0.4)
    cycle = ck.plan_cycle(ur5, [ck.Waypoint("a", q=a), ck.Waypoint("b", q=b)])
    assert ck.check_limits(cycle, ur5).ok
    np.testing.assert_array_equal(cycle.q[-1], b)
    with pytest.raises(ck.InvalidArgumentError, match=r"^amax: .*amax="):
        ck.plan_cycle(ur5, [ck.Waypoint("a", q=a), ck.Waypoint("b", q=b)], vmax=math.inf)
    timed = [ck.Waypoint("a", q=a), ck.Waypoint("b", q=b, duration=2.0)]
    assert ck.plan_cycle(ur5, timed, vmax=math.inf).duration == pytest.approx(2.0)


def test_a_waypoint_duration_too_short_for_the_limits_is_refused(arm: ck.CucumberArm) -> None:
    fast = [ck.Waypoint("a", q=HOME), ck.Waypoint("b", q=(1.0, 0.8, -1.2, 0.4), duration=0.05)]
    with pytest.raises(ck.InvalidArgumentError, match=r"^duration: expected at least .*'b'"):
        ck.plan_cycle(arm, fast)
    slow = [ck.Waypoint("a", q=HOME), ck.Waypoint("b", q=(1.0, 0.8, -1.2, 0.4), duration=5.0)]
    assert ck.check_limits(ck.plan_cycle(arm, slow), arm).ok
