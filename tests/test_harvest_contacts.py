"""What a cycle may touch, poses for 6-DOF waypoints, retarget around obstacles (issue 35
items 3, 4 and 6)."""

from __future__ import annotations

import pickle

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from cukekin.motion import Leg

from .robots import robot_arm

ROW_HOME = (-1.5, 1.5, -1.5, 1.5)


@pytest.fixture(scope="module")
def row_cycle() -> tuple[ck.CollisionChecker, ck.HarvestCycle]:
    arm = ck.CucumberArm()
    row = ck.plant_row(seed=0)
    checker = ck.CollisionChecker(arm, row.scene)
    fruit = "fruit1_0"
    position = tuple(float(v) for v in row.fruit_centers[row.fruit_names.index(fruit)])
    waypoints = [
        ck.Waypoint("home", q=ROW_HOME),
        ck.Waypoint("grasp", position=position, approach=0.1, touches=(fruit,)),
        ck.Waypoint("cut", position=position, duration=0.5, retreat=0.1, touches=(fruit,)),
        ck.Waypoint("home", q=ROW_HOME),
    ]
    return checker, ck.plan_cycle(arm, waypoints, checker=checker, seed=0)


def test_checking_a_cycle_honours_what_it_may_touch(
    row_cycle: tuple[ck.CollisionChecker, ck.HarvestCycle],
) -> None:
    # Issue 35 item 6: checker.check(cycle) reported the grasped fruit.
    checker, cycle = row_cycle
    touching = [leg for leg in cycle.legs if leg.touches]
    assert {leg.leg for leg in touching} >= {"approach", "retreat"}
    assert all(leg.touches == ("fruit1_0",) for leg in touching)
    report = checker.check(cycle)
    assert report.ok, report
    # without the cycle's contacts the grasp touches the fruit
    plain = ck.Trajectory(cycle.t, cycle.q, cycle.dq, cycle.ddq)
    bare = checker.check(plain)
    assert not bare.ok and "fruit1_0" in (bare.pair or ())
    # the contacts survive a pickle
    again = pickle.loads(pickle.dumps(cycle))
    assert again.allowed_contacts == cycle.allowed_contacts


def test_the_contacts_hold_only_on_their_legs(
    row_cycle: tuple[ck.CollisionChecker, ck.HarvestCycle],
) -> None:
    checker, cycle = row_cycle
    # a cycle whose contacts are moved onto the wrong leg is caught again
    wrong = [leg._replace(touches=()) for leg in cycle.legs]
    wrong[0] = wrong[0]._replace(touches=("fruit1_0",))
    moved = ck.HarvestCycle(
        ck.Trajectory(cycle.t, cycle.q, cycle.dq, cycle.ddq),
        cycle.names,
        cycle.q_waypoints,
        cycle.arrival_times,
        cycle.period,
        tuple(wrong),
    )
    report = checker.check(moved)
    assert not report.ok and report.pair is not None and "fruit1_0" in report.pair
    assert report.time is not None and report.time > cycle.legs[0].end


def test_a_pose_waypoint_fixes_the_approach_direction() -> None:
    # Issue 35 item 4: the approach was (0.69, 0.70, -0.17) instead of +x.
    arm = robot_arm("ur5")
    home = np.array([0.0, -1.2, 1.4, -1.8, -1.57, 0.0])
    pose = np.eye(4)
    pose[:3, :3] = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # z along +x
    pose[:3, 3] = [0.45, 0.15, 0.35]
    for given in (pose, pin.SE3(pose[:3, :3], pose[:3, 3])):
        waypoints = [
            ck.Waypoint("home", q=tuple(home)),
            ck.Waypoint("grasp", pose=given, approach=0.08),
        ]
        cycle = ck.plan_cycle(arm, waypoints)
        legs = {leg.leg: leg for leg in cycle.legs}
        line = legs["approach"]
        first = round(line.start / cycle.period)
        tool = np.asarray(arm.fk(cycle.q[first:]))
        direction = tool[-1, :3, 3] - tool[0, :3, 3]
        np.testing.assert_allclose(direction / np.linalg.norm(direction), [1, 0, 0], atol=1e-6)
        np.testing.assert_allclose(tool[-1], pose, atol=1e-6)
        np.testing.assert_allclose(
            tool[:, :3, :3], np.broadcast_to(pose[:3, :3], (len(tool), 3, 3)), atol=1e-6
        )


def test_a_pose_waypoint_is_checked() -> None:
    with pytest.raises(ck.ShapeError, match=r"^pose"):
        ck.Waypoint("grasp", pose=np.eye(3))
    with pytest.raises(ck.InvalidArgumentError, match=r"^q"):
        ck.Waypoint("grasp", position=(0.5, 0.0, 0.5), pose=np.eye(4))
    with pytest.raises(ck.InvalidArgumentError, match=r"^pose.*6 or more"):
        ck.plan_cycle(
            ck.CucumberArm(),
            [ck.Waypoint("a", q=(0.0, 0.8, -1.2, 0.4)), ck.Waypoint("b", pose=np.eye(4))],
        )
    kept = ck.Waypoint("b", pose=np.eye(4))
    assert pickle.loads(pickle.dumps(kept)) == kept


def test_retarget_with_a_checker_goes_around_what_the_direct_move_hits() -> None:
    # Issue 35 item 3: a retargeted move hit the leaf.
    arm = ck.CucumberArm()
    q0 = np.array([-0.6, 0.8, -1.2, 0.4])
    goal = np.array([0.6, 0.8, -1.2, 0.4])
    leaf = ck.Scene()
    middle = np.asarray(arm.fk((q0 + goal) / 2))[:3, 3]
    leaf.add_sphere(middle, 0.06, name="leaf")
    checker = ck.CollisionChecker(arm, leaf)
    dq = np.array([0.3, 0.0, 0.0, 0.0])
    ddq = np.zeros(4)
    direct = ck.retarget(q0, dq, ddq, goal, vmax=1.0, amax=2.0, jmax=20.0)
    assert not checker.check(direct).ok
    move = ck.retarget(q0, dq, ddq, goal, vmax=1.0, amax=2.0, jmax=20.0, checker=checker, seed=1)
    assert checker.check(move).ok
    np.testing.assert_array_equal(move.q[0], q0)
    np.testing.assert_array_equal(move.dq[0], dq)
    np.testing.assert_allclose(move.q[-1], goal, atol=1e-12)
    assert ck.check_limits(move, arm, vmax=1.0, amax=2.0, jmax=20.0, rtol=1e-6).ok
    assert move.joint_names == arm.joint_names
    # a free direct move is returned as it is
    near = q0 + 0.05
    free = ck.retarget(q0, dq, ddq, near, vmax=1.0, amax=2.0, jmax=20.0, checker=checker)
    np.testing.assert_array_equal(
        free.q, ck.retarget(q0, dq, ddq, near, vmax=1.0, amax=2.0, jmax=20.0).q
    )


def test_retarget_refuses_a_stop_that_collides() -> None:
    arm = ck.CucumberArm()
    q0 = np.array([-0.6, 0.8, -1.2, 0.4])
    scene = ck.Scene()
    scene.add_sphere(np.asarray(arm.fk(q0))[:3, 3], 0.05, name="leaf")  # the arm is in it
    checker = ck.CollisionChecker(arm, scene)
    with pytest.raises(ck.PlanningFailed, match="stop"):
        ck.retarget(
            q0, np.zeros(4), np.zeros(4), q0 + 0.5, vmax=1, amax=2, jmax=20, checker=checker
        )
    with pytest.raises(ck.InvalidArgumentError, match=r"^checker"):
        ck.retarget(q0, np.zeros(4), np.zeros(4), q0, vmax=1, amax=2, jmax=20, checker=arm)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "leg",
    [
        Leg("a", "joint move", float("nan"), 1.0),
        Leg("a", "joint move", 0.0, 1.0, "fruit"),  # type: ignore[arg-type]
        Leg("a", "joint move", 2.0, 1.0),
    ],
)
def test_a_cycles_legs_are_checked(leg: ck.Leg) -> None:
    move = ck.sampled_cycloidal(np.zeros(4), np.full(4, 0.1), duration=1.0)
    with pytest.raises(ck.InvalidArgumentError, match=r"^legs"):
        ck.HarvestCycle(move, ("a", "b"), np.zeros((2, 4)), np.array([0.0, 1.0]), 0.01, (leg,))
