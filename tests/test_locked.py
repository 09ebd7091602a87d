"""Locked joints (issue 33 item 4): Arm.locked holds joints at values and removes them from q.

The reference is Pinocchio's own buildReducedModel on the URDF parsed without mimic (each
mimic joint then given its primary's value by hand), so the URDF reduction is checked
against an independent implementation of the same operation.
"""

from __future__ import annotations

import math
import pickle
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin.rail._mounted import mounted_urdf
from cukekin.view._arm_geometry import ArmGeometry

from .robots import dense, robot_arm, robot_file, ur5_model
from .urdf_cases import random_urdfs

FINGER = "panda_finger_joint1"


def _share() -> Path:
    """The folder holding ``example-robot-data/`` (what its ``package://`` names start from)."""
    return robot_file("ur_description/urdf/ur5_robot.urdf").parents[4]


def _reduced(text: str, values: dict[str, float]) -> Any:
    """buildReducedModel of the URDF without mimic, ``values`` locked (mimic joints follow)."""
    free = pin.buildModelFromXML(text)
    q = pin.neutral(free)
    held = dict(values)
    if "panda_finger_joint1" in held:
        held["panda_finger_joint2"] = held["panda_finger_joint1"]  # the Panda's <mimic>
    ids = []
    for name, value in held.items():
        joint = free.joints[free.getJointId(name)]
        if joint.nq == 2:
            q[joint.idx_q : joint.idx_q + 2] = (math.cos(value), math.sin(value))
        else:
            q[joint.idx_q] = value
        ids.append(free.getJointId(name))
    return pin.buildReducedModel(free, sorted(ids), q)


def _frames(model: Any, q: np.ndarray) -> dict[str, np.ndarray]:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    frames = enumerate(model.frames)
    return {f"{f.name}/{f.type}": np.asarray(data.oMf[k].homogeneous) for k, f in frames}


@pytest.fixture(scope="module")
def panda() -> ck.Arm:
    return robot_arm("panda")


def test_the_panda_with_its_fingers_locked_matches_build_reduced_model(panda: ck.Arm) -> None:
    locked = panda.locked({FINGER: 0.03})
    assert isinstance(locked, ck.LockedArm) and locked.n == panda.n - 1 == 7
    assert locked.joint_names == panda.joint_names[:7]
    assert not any("Mimic" in j.shortname() for j in locked.model.joints)  # the mimic is held
    reference = _reduced(panda.urdf, {FINGER: 0.03})
    q = np.random.default_rng(0).uniform(locked.lower, locked.upper, (5, 7))
    for row in q:
        ours, theirs = _frames(locked.model, row), _frames(reference, row)
        for name in ("panda_leftfinger/BODY", "panda_rightfinger/BODY", "panda_hand/BODY"):
            np.testing.assert_allclose(ours[name], theirs[name], atol=1e-12)
        hand = theirs["panda_hand/BODY"]
        np.testing.assert_allclose(locked.fk(row), hand, atol=1e-12)
        np.testing.assert_allclose(locked.fk(row), panda.fk(locked.parent_q(row)), atol=1e-12)
    # the right finger follows the held first one: 30 mm either side of the hand's y axis
    fingers = _frames(locked.model, q[0])
    left, right = fingers["panda_leftfinger/BODY"], fingers["panda_rightfinger/BODY"]
    gap = np.linalg.inv(fingers["panda_hand/BODY"]) @ (left[:, 3] - right[:, 3])
    np.testing.assert_allclose(gap[:3], [0.0, 0.06, 0.0], atol=1e-12)
    np.testing.assert_allclose(locked.fk(q), panda.fk(locked.parent_q(q)), atol=1e-12)


@settings(max_examples=30)
@given(random_urdfs(), st.integers(0, 2**32 - 1))
def test_random_chains_locked_match_build_reduced_model(urdf: str, seed: int) -> None:
    assume(urdf.count('type="fixed"') <= urdf.count("<joint ") - 2)  # two joints that move
    arm = ck.Arm.from_urdf(urdf, tool_frame="tool")
    rng = np.random.default_rng(seed)
    count = int(rng.integers(1, len(arm.joint_names)))
    names = [str(n) for n in rng.choice(arm.joint_names, count, replace=False)]
    values = {}
    for name in names:
        k = int(arm.model.joints[arm.model.getJointId(name)].idx_q)
        low, high = arm.lower[k], arm.upper[k]
        values[name] = float(rng.uniform(low, high)) if np.isfinite(low) else float(rng.normal())
    locked = ck.LockedArm(arm, values)
    reference = _reduced(arm.urdf, values)
    assert locked.n == reference.nq and locked.nv == reference.nv
    q = np.array([pin.randomConfiguration(reference) for _ in range(3)])
    q = np.where(np.isfinite(q), q, 0.0)
    tool = reference.getFrameId("tool", pin.BODY)
    for row in q:
        data = reference.createData()
        pin.framesForwardKinematics(reference, data, row)
        np.testing.assert_allclose(locked.fk(row), data.oMf[tool].homogeneous, atol=1e-10)
        pin.computeJointJacobians(reference, data, row)
        jacobian = pin.getFrameJacobian(reference, data, tool, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(locked.jacobian(row), jacobian.reshape(6, -1), atol=1e-10)
        np.testing.assert_allclose(locked.fk(row), arm.fk(locked.parent_q(row)), atol=1e-10)


def test_limits_and_names_are_the_parents() -> None:
    arm = ck.CucumberArm()
    locked = ck.LockedArm(arm, {"shoulder": 0.5})
    assert locked.joint_names == ("waist", "elbow", "wrist")
    keep = [0, 2, 3]
    for ours, theirs in (
        (locked.lower, arm.lower),
        (locked.upper, arm.upper),
        (locked.velocity_limit, arm.velocity_limit),
        (locked.acceleration_limit, arm.acceleration_limit),  # the D-H table's, not inf
    ):
        np.testing.assert_array_equal(ours, theirs[keep])
        assert not ours.flags.writeable
    assert dict(locked.locked_joints) == {"shoulder": 0.5} and locked.parent is arm
    with pytest.raises(TypeError):
        locked.locked_joints["shoulder"] = 0.1  # type: ignore[index]
    q = np.array([0.2, -0.4, 0.1])
    np.testing.assert_array_equal(locked.parent_q(q), [0.2, 0.5, -0.4, 0.1])
    assert locked.parent_q(np.zeros((2, 4, 3))).shape == (2, 4, 4)
    np.testing.assert_allclose(locked.fk(q), arm.fk([0.2, 0.5, -0.4, 0.1]), atol=1e-12)
    assert locked.within_limits(q) and not locked.within_limits([0.2, 0.4, 0.1])
    assert "shoulder=0.5 locked" in str(locked)


def test_ik_on_a_locked_arm(panda: ck.Arm) -> None:
    locked = ck.LockedArm(panda, {FINGER: 0.0, "panda_joint7": 0.3})
    rng = np.random.default_rng(2)
    q = rng.uniform(locked.lower, locked.upper, (6, locked.n))
    solution = locked.ik(locked.fk(q)[:, :3, 3])
    assert solution.all_ok
    np.testing.assert_allclose(locked.fk(solution.q)[:, :3, 3], locked.fk(q)[:, :3, 3], atol=1e-6)
    assert locked.within_limits(solution.q).all()


def test_a_continuous_joint_is_locked_at_an_angle() -> None:
    urdf = (
        '<robot name="r"><link name="a"/><link name="b"/><link name="tool"/>'
        '<joint name="spin" type="continuous"><parent link="a"/><child link="b"/>'
        '<axis xyz="0 0 1"/></joint><joint name="arm" type="prismatic"><parent link="b"/>'
        '<child link="tool"/><origin xyz="0.1 0 0"/><axis xyz="1 0 0"/>'
        '<limit lower="0" upper="0.5" effort="1" velocity="1"/></joint></robot>'
    )
    arm = ck.Arm.from_urdf(urdf, tool_frame="tool")
    spin = ck.LockedArm(arm, {"spin": 4.0})  # a continuous joint has no limits
    assert spin.n == 1
    np.testing.assert_allclose(
        spin.fk([0.2]), arm.fk([math.cos(4.0), math.sin(4.0), 0.2]), atol=1e-12
    )
    slide = ck.LockedArm(arm, {"arm": 0.25})
    assert (slide.n, slide.nv) == (2, 1)
    np.testing.assert_array_equal(slide.parent_q([0.0, 1.0]), [0.0, 1.0, 0.25])


def test_an_arm_from_a_bare_model_is_reduced_by_pinocchio() -> None:
    arm = ck.Arm.from_model(ur5_model(), "tool0")
    locked = ck.LockedArm(arm, {"wrist_3_joint": 1.0, "shoulder_pan_joint": -0.5})
    assert locked.n == 4
    q = np.random.default_rng(3).uniform(locked.lower, locked.upper, (4, 4))
    np.testing.assert_allclose(locked.fk(q), arm.fk(locked.parent_q(q)), atol=1e-12)
    again = pickle.loads(pickle.dumps(locked))
    np.testing.assert_allclose(again.fk(q), locked.fk(q), atol=0)


def test_pickling_and_locking_twice(panda: ck.Arm) -> None:
    once = ck.LockedArm(panda, {FINGER: 0.02})
    twice = ck.LockedArm(once, {"panda_joint1": 0.4})
    for arm in (once, twice):
        again = pickle.loads(pickle.dumps(arm))
        assert type(again) is ck.LockedArm and again.joint_names == arm.joint_names
        assert dict(again.locked_joints) == dict(arm.locked_joints)
        q = np.random.default_rng(4).uniform(arm.lower, arm.upper, (3, arm.n))
        np.testing.assert_allclose(again.fk(q), arm.fk(q), atol=0)
    q = np.random.default_rng(5).uniform(twice.lower, twice.upper, twice.n)
    np.testing.assert_allclose(twice.fk(q), panda.fk(once.parent_q(twice.parent_q(q))), atol=1e-12)


def test_a_locked_cucumber_arm_keeps_its_gripper_in_the_checker() -> None:
    arm = ck.CucumberArm()
    locked = ck.LockedArm(arm, {"waist": 0.0})
    assert locked.approach_column == arm.approach_column == 0
    checker = ck.CollisionChecker(locked, ck.plant_row().scene)
    names = [s.name for s in ck.default_end_effector(arm).shapes]
    assert [s.name for s in checker.end_effector.shapes] == names
    q = np.array([[0.3, -0.6, 0.3], [1.5, -1.5, 1.5]])
    full = np.column_stack([np.zeros(2), q])
    assert (
        checker.free(q).tolist()
        == ck.CollisionChecker(arm, ck.plant_row().scene).free(full).tolist()
    )


def test_the_locked_panda_checks_and_plans(panda: ck.Arm) -> None:
    locked = ck.LockedArm(panda, {FINGER: 0.035})
    srdf = robot_file("panda_description/srdf/panda.srdf")
    scene = ck.plant_row(row_distance=0.45, plants=4, fruit_per_plant=2, seed=3).scene
    checker = ck.CollisionChecker(locked, scene, package_dirs=[_share()], srdf=srdf)
    full = ck.CollisionChecker(panda, scene, package_dirs=[_share()], srdf=srdf)
    rng = np.random.default_rng(6)
    q = rng.uniform(locked.lower, locked.upper, (300, locked.n))
    free = checker.free(q)
    assert free.tolist() == full.free(locked.parent_q(q)).tolist() and 0 < free.sum() < 300
    start, goal = q[free][0], q[free][109]  # a pair whose straight segment collides
    assert not checker.check_segment(start, goal).ok
    assert not full.check_segment(locked.parent_q(start), locked.parent_q(goal)).ok
    plan = ck.plan_path(checker, start, goal, timeout=5.0, seed=1)
    waypoints = np.asarray(plan)
    np.testing.assert_array_equal(waypoints[[0, -1]], [start, goal])
    assert checker.free(dense(waypoints, 0.005)).all()  # every 0.005 rad


def test_a_locked_arm_is_drawn_as_its_parent(panda: ck.Arm) -> None:
    locked = ck.LockedArm(panda, {FINGER: 0.01})
    ours, theirs = ArmGeometry(locked, [_share()]), ArmGeometry(panda, [_share()])
    assert [p.name for p in ours.parts] == [p.name for p in theirs.parts]
    q = np.random.default_rng(7).uniform(locked.lower, locked.upper, locked.n)
    np.testing.assert_allclose(ours.poses(q), theirs.poses(locked.parent_q(q)), atol=1e-12)


def _translation(vector: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, 3] = vector
    return out


@settings(max_examples=25)
@given(
    st.floats(0.0, 2.0),
    st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4),
    st.floats(-math.pi, math.pi),
)
def test_a_rail_axis_locked_puts_the_base_there(s: float, u: list[float], yaw: float) -> None:
    arm = ck.CucumberArm()
    frame = np.eye(4)
    frame[:3, :3] = pin.rpy.rpyToMatrix(0.0, 0.0, yaw)
    frame[:3, 3] = (1.0, -0.5, 0.2)
    axis = np.array([1.0, 0.0, 0.0])
    mounted = ck.Arm.from_urdf(mounted_urdf(arm, frame, axis, 2.0), tool_frame=arm.tool_frame)
    locked = ck.LockedArm(mounted, {"rail": s})
    q = arm.lower + np.asarray(u) * (arm.upper - arm.lower)
    base = frame @ _translation(s * axis)  # the base moved s along the rail
    np.testing.assert_allclose(locked.fk(q), base @ arm.fk(q), atol=1e-12)
    np.testing.assert_allclose(locked.fk(q), mounted.fk(np.concatenate([[s], q])), atol=1e-12)


@pytest.mark.parametrize(
    ("joints", "error", "words"),
    [
        ({"nope": 0.0}, ck.InvalidArgumentError, "moving joints"),
        ({"panda_finger_joint2": 0.0}, ck.InvalidArgumentError, "lock the primary"),
        ({FINGER: 0.5}, ck.JointLimitError, "outside its limits"),
        ({"panda_joint4": 0.0}, ck.JointLimitError, "panda_joint4"),
        ({FINGER: float("nan")}, ck.NonFiniteError, "finite"),
        ({FINGER: float("inf")}, ck.NonFiniteError, "finite"),
        ({FINGER: True}, ck.InvalidArgumentError, "a number"),
        ({FINGER: "0.01"}, ck.InvalidArgumentError, "a number"),
        ({FINGER: np.array([0.01, 0.02])}, ck.InvalidArgumentError, "a number"),
        ({3: 0.0}, ck.InvalidArgumentError, "moving joints"),
        ({}, ck.InvalidArgumentError, "at least one joint"),
        ([(FINGER, 0.0)], ck.InvalidArgumentError, "a mapping"),
        (None, ck.InvalidArgumentError, "a mapping"),
    ],
)
def test_bad_locks_are_refused(panda: ck.Arm, joints: Any, error: type, words: str) -> None:
    with pytest.raises(error, match=r"^joints") as raised:
        panda.locked(joints)
    assert words in str(raised.value)
    assert isinstance(raised.value, ck.CukekinError)


def test_locking_every_joint_is_refused() -> None:
    arm = ck.CucumberArm()
    with pytest.raises(ck.InvalidArgumentError, match=r"^joints: .*at least one joint left"):
        arm.locked(dict.fromkeys(arm.joint_names, 0.0))
    locked = ck.LockedArm(
        arm, {"waist": 0.0, "shoulder": 0.1, "elbow": -0.1}
    )  # three of four: fine
    assert locked.n == 1
    with pytest.raises(ck.InvalidArgumentError, match=r"^joints: .*at least one joint left"):
        locked.locked({"wrist": 0.0})


def test_numpy_values_and_the_limits_themselves_are_accepted(panda: ck.Arm) -> None:
    upper = float(panda.upper[panda.joint_names.index(FINGER)])
    locked = ck.LockedArm(panda, {FINGER: np.float32(upper), "panda_joint1": np.int64(0)})
    assert locked.locked_joints[FINGER] == pytest.approx(upper)
    assert isinstance(locked.locked_joints["panda_joint1"], float)


def test_a_locked_arm_is_made_only_of_an_arm() -> None:
    arm = ck.CucumberArm()
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm: expected an Arm"):
        ck.LockedArm(arm.dh, {"waist": 0.0})  # type: ignore[arg-type]
    with pytest.raises(ck.CukekinError, match=r"LockedArm\(arm, joints\)"):
        ck.LockedArm.from_urdf(arm.urdf)
    with pytest.raises(ck.CukekinError, match=r"LockedArm\(arm, joints\)"):
        ck.LockedArm.from_model(arm.model, "tool")
    with pytest.raises(ck.CukekinError, match=r"LockedArm\(arm, joints\)"):
        ck.LockedArm.from_dh_json("arm.json")
    with pytest.raises(ck.ShapeError, match=r"^q"):
        ck.LockedArm(arm, {"waist": 0.0}).parent_q(np.zeros(4))


def test_a_zero_d_array_value_is_a_number() -> None:
    arm = ck.CucumberArm()
    locked = ck.LockedArm(arm, {"waist": np.array(0.25)})  # type: ignore[dict-item]
    assert locked.locked_joints["waist"] == 0.25
    checker = ck.CollisionChecker(locked, ck.plant_row().scene)
    again = pickle.loads(pickle.dumps(checker))  # a checker of a locked arm crosses processes
    q = np.array([[0.3, -0.6, 0.3], [1.5, -1.5, 1.5]])
    assert again.free(q).tolist() == checker.free(q).tolist()
    assert type(again.arm) is ck.LockedArm


def test_locking_leaves_the_warning_filters_alone() -> None:
    # Locking read the parent's deprecated Arm.approach_column inside
    # warnings.catch_warnings, which changes the process's filters (every thread's) while it
    # runs: two threads locking at once could leave DeprecationWarning ignored for good.
    silenced = ("ignore", None, DeprecationWarning, None, 0)  # what simplefilter put first
    seen: list[Any] = []

    class Spy(ck.Arm):
        @property
        def approach_column(self) -> int:
            seen.append(warnings.filters[0])
            return 1

    arm = Spy.from_urdf(ck.CucumberArm().urdf)
    with warnings.catch_warnings():
        warnings.simplefilter("default")  # a first filter of the test's own
        locked = arm.locked({arm.joint_names[0]: 0.1})
    assert locked.approach_column == 1 and seen  # a subclass's own column is read
    assert silenced not in seen
    generic = ck.Arm.from_urdf(ck.CucumberArm().urdf).locked({arm.joint_names[0]: 0.1})
    assert generic.approach_column == 2
    assert ck.CucumberArm().locked({arm.joint_names[0]: 0.1}).approach_column == 0
