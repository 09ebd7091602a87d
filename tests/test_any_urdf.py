"""Any URDF or Pinocchio model as an Arm: batched FK, Jacobian and IK against Pinocchio."""

from __future__ import annotations

import multiprocessing
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin.model import _pinocchio
from tests.reference_kinematics import model_configurations, pinocchio_fk_jacobian
from tests.robots import ROBOTS, robot_arm, robot_file
from tests.urdf_cases import random_urdfs


@settings(max_examples=40, deadline=None)
@given(random_urdfs(), st.integers(0, 2**32 - 1))
def test_random_models_match_pinocchio(urdf: str, seed: int) -> None:
    model = pin.buildModelFromXML(urdf)
    if model.nq == 0:
        with pytest.raises(ck.InvalidArgumentError, match="moving joint"):
            ck.Arm.from_urdf(urdf, tool_frame="tool")
        return
    arm = ck.Arm.from_urdf(urdf, tool_frame="tool")
    q = model_configurations(model, 7, seed)
    poses, jacobians = pinocchio_fk_jacobian(model, q, model.getFrameId("tool"))
    np.testing.assert_allclose(arm.fk(q), poses, rtol=0, atol=1e-12)
    np.testing.assert_allclose(arm.jacobian(q), jacobians, rtol=0, atol=1e-10)
    np.testing.assert_allclose(arm.fk(q[0]), poses[0], rtol=0, atol=1e-12)
    assert arm.jacobian(q).shape == (7, 6, model.nv)
    via_model = ck.Arm.from_model(model, "tool")  # the serialized entry point
    np.testing.assert_array_equal(via_model.fk(q), arm.fk(q))
    np.testing.assert_array_equal(via_model.jacobian(q), arm.jacobian(q))
    assert arm.within_limits(q).all()


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request: pytest.FixtureRequest) -> ck.Arm:
    return robot_arm(request.param)


def test_example_robot_data_fk_and_jacobian(robot: ck.Arm) -> None:
    q = model_configurations(robot.model, 50, 1)
    poses, jacobians = pinocchio_fk_jacobian(robot.model, q, robot.tool_frame_id)
    np.testing.assert_allclose(robot.fk(q), poses, rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.jacobian(q), jacobians, rtol=0, atol=1e-10)


def test_limits_names_and_se3(robot: ck.Arm) -> None:
    model = robot.model
    # A mimic joint (the Panda's second finger) takes no entry of q: not a joint name.
    assert robot.joint_names == tuple(
        n for n, j in zip(model.names[1:], model.joints[1:], strict=True) if j.nq
    )
    np.testing.assert_array_equal(robot.lower, model.lowerPositionLimit)
    np.testing.assert_array_equal(robot.upper, model.upperPositionLimit)
    np.testing.assert_array_equal(robot.velocity_limit, model.velocityLimit)
    assert robot.acceleration_limit.shape == (model.nv,)
    q = model_configurations(model, 1, 2)[0]
    pose = robot.fk_se3(q)
    assert isinstance(pose, pin.SE3)
    np.testing.assert_array_equal(pose.homogeneous, robot.fk(q))
    with pytest.raises(ck.CukekinError, match="D-H"):
        _ = robot.dh


@pytest.mark.parametrize("kind", ["pose", "position"])
def test_ik_solves_in_limit_targets(robot: ck.Arm, kind: str) -> None:
    q_true = model_configurations(robot.model, 200, 3)
    poses = robot.fk(q_true)
    targets = poses if kind == "pose" else poses[..., :3, 3]
    solution = robot.ik(targets)
    assert solution.all_ok
    assert robot.within_limits(solution.q).all()
    reached = robot.fk(solution.q)
    np.testing.assert_allclose(reached[..., :3, 3], poses[..., :3, 3], rtol=0, atol=1e-10)
    if kind == "pose":
        np.testing.assert_allclose(reached[..., :3, :3], poses[..., :3, :3], rtol=0, atol=1e-10)
    assert float(solution.residual.max()) <= 1e-12
    assert solution.q.flags.writeable is False and solution.status.flags.writeable is False


def test_ik_batch_equals_single_and_is_deterministic(robot: ck.Arm) -> None:
    targets = robot.fk(model_configurations(robot.model, 15, 4)).reshape(3, 5, 4, 4)
    batch = robot.ik(targets, seed=9)
    assert batch.q.shape == (3, 5, robot.n) and batch.status.shape == (3, 5)
    single = robot.ik(targets[1, 2], seed=9)
    assert single.q.shape == (robot.n,)
    np.testing.assert_array_equal(robot.ik(targets, seed=9).q, batch.q)
    flat = robot.ik(targets.reshape(15, 4, 4), seed=9)
    np.testing.assert_array_equal(flat.q.reshape(3, 5, -1), batch.q)
    listed = robot.ik([pin.SE3(t) for t in targets[0]], seed=9)
    np.testing.assert_array_equal(listed.q, batch.q[0])


def test_ik_same_with_any_thread_count(robot: ck.Arm, monkeypatch: pytest.MonkeyPatch) -> None:
    targets = robot.fk(model_configurations(robot.model, 64, 5))
    q = model_configurations(robot.model, 20_000, 6)
    many = robot.ik(targets).q
    fk_many = robot.fk(q)
    monkeypatch.setenv("CUKEKIN_NUM_THREADS", "1")
    np.testing.assert_array_equal(robot.ik(targets).q, many)
    np.testing.assert_array_equal(robot.fk(q), fk_many)


def test_position_plus_approach_direction_mask() -> None:
    arm = robot_arm("ur5")
    goal = arm.fk(model_configurations(arm.model, 30, 7))
    solution = arm.ik(goal, weights=[1, 1, 1, 1, 1, 0], seed=1)
    assert solution.all_ok
    reached = arm.fk(solution.q)
    np.testing.assert_allclose(reached[..., :3, 3], goal[..., :3, 3], atol=1e-10)
    np.testing.assert_allclose(reached[..., :3, 2], goal[..., :3, 2], atol=1e-10)  # tool z
    masked = arm.ik(goal[..., :3, 3], weights=[True, True, False])  # x and y only
    assert masked.all_ok
    np.testing.assert_allclose(arm.fk(masked.q)[..., :2, 3], goal[..., :2, 3], atol=1e-10)


def test_unreachable_costs_at_most_the_budget() -> None:
    arm = robot_arm("ur5")
    # Out of reach (the arm reaches about 0.95 m from its shoulder) but inside the chain's
    # reach bound (1.24 m: test_a_target_beyond_the_reach_bound_spends_no_iteration).
    targets = np.array([[1.05, 0.0, 0.3], [0.3, 0.2, 0.4], [np.nan, 0.0, 0.0]])
    # Without the seed bank: the neutral first start, random restarts.
    solution = arm.ik(targets, max_iterations=12, restarts=4, seed_bank=0)
    assert list(solution.status) == [
        ck.IKStatus.OUT_OF_REACH,
        ck.IKStatus.OK,
        ck.IKStatus.NON_FINITE,
    ]
    assert solution.iterations[0] <= 12 * 5 and solution.attempts[0] == 5
    assert np.isnan(solution.q[0]).all() and np.isnan(solution.q[2]).all()
    assert np.isnan(solution.residual[0]) and solution.error[0] > 0.05
    # With it (the default) the same budget and meanings; which start ends best, and so
    # whether that start rests on a limit (JOINT_LIMIT), depends on where the starts begin.
    banked = arm.ik(targets, max_iterations=12, restarts=4)
    assert banked.status[0] in (ck.IKStatus.OUT_OF_REACH, ck.IKStatus.JOINT_LIMIT)
    assert list(banked.status[1:]) == [ck.IKStatus.OK, ck.IKStatus.NON_FINITE]
    assert banked.iterations[0] <= 12 * 5 and banked.attempts[0] == 5
    assert np.isnan(banked.q[0]).all() and banked.error[0] > 0.05
    with pytest.raises(ck.IKNotConverged):
        arm.ik(targets[:1], max_iterations=5, restarts=0, strict=True)


def test_limits_are_respected_on_a_limited_arm() -> None:
    arm = robot_arm("panda")
    q = model_configurations(arm.model, 100, 8)
    q[:, 3] = arm.upper[3]  # a joint exactly on its limit
    solution = arm.ik(arm.fk(q))
    assert solution.all_ok and arm.within_limits(solution.q).all()


def test_q_near_seeds_the_first_start() -> None:
    arm = robot_arm("ur5")
    q = model_configurations(arm.model, 10, 9)
    solution = arm.ik(arm.fk(q), q_near=q, restarts=0)
    assert solution.all_ok and (solution.iterations == 0).all()
    np.testing.assert_array_equal(solution.q, q)


def test_the_continuous_joint_keeps_unit_cos_sin() -> None:
    urdf = (
        '<robot name="r"><link name="a"/><link name="b"/><link name="tool"/>'
        '<joint name="spin" type="continuous"><parent link="a"/><child link="b"/>'
        '<axis xyz="0 0 1"/></joint><joint name="arm" type="prismatic"><parent link="b"/>'
        '<child link="tool"/><origin xyz="0.1 0 0"/><axis xyz="1 0 0"/>'
        '<limit lower="0" upper="0.5" effort="1" velocity="1"/></joint></robot>'
    )
    arm = ck.Arm.from_urdf(urdf, tool_frame="tool")
    assert (arm.n, arm.nv) == (3, 2) and arm.joint_names == ("spin", "arm")
    assert arm.lower[0] == -np.inf and arm.upper[2] == 0.5
    solution = arm.ik([[0.0, 0.4, 0.0], [-0.3, 0.0, 0.0]])
    assert solution.all_ok
    np.testing.assert_allclose(np.hypot(solution.q[:, 0], solution.q[:, 1]), 1.0, atol=1e-12)
    np.testing.assert_allclose(arm.fk(solution.q)[:, 1, 3], [0.4, 0.0], atol=1e-12)


def _child_fk(urdf: str, q: np.ndarray) -> Any:
    return ck.Arm.from_urdf(urdf, tool_frame="tool0").fk(q)


@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_children_after_a_big_batch(method: str) -> None:
    urdf = robot_file(ROBOTS["ur5"][0]).read_text()
    arm = ck.Arm.from_urdf(urdf, tool_frame="tool0")
    q = model_configurations(arm.model, 70_000, 10)
    expected = arm.fk(q)
    with multiprocessing.get_context(method).Pool(1) as pool:
        result = pool.apply_async(_child_fk, (urdf, q[:5000])).get(timeout=120)
    np.testing.assert_array_equal(result, expected[:5000])


def test_entry_points() -> None:
    path = robot_file(ROBOTS["ur5"][0])
    by_path = ck.Arm.from_urdf(path, tool_frame="tool0")
    by_str_path = ck.Arm.from_urdf(str(path), tool_frame="tool0")
    by_text = ck.Arm.from_urdf(path.read_text(), tool_frame="tool0")
    q = model_configurations(by_path.model, 3, 11)
    np.testing.assert_array_equal(by_path.fk(q), by_text.fk(q))
    np.testing.assert_array_equal(by_str_path.jacobian(q), by_text.jacobian(q))
    assert "tool0" in by_text.urdf
    with pytest.raises(ck.CukekinError, match="URDF"):
        _ = ck.Arm.from_model(by_path.model, "tool0").urdf


def test_the_dh_arm_keeps_its_hooks(arm: ck.CucumberArm) -> None:
    q = np.array([[0.1, 0.5, -0.4, 0.2], [0.0, 0.3, -0.2, -0.1]])
    generic = ck.Arm.from_urdf(arm.urdf, tool_frame="tool")
    np.testing.assert_allclose(generic.fk(q), arm.fk(q), atol=1e-12)
    np.testing.assert_allclose(generic.jacobian(q), arm.jacobian(q), atol=1e-12)
    assert arm.dh.n == 4 and "l4=0.1676" in repr(arm) and "tool_frame" in repr(generic)


def test_bad_input() -> None:
    arm = robot_arm("ur5")
    with pytest.raises(ck.FrameNotFound) as info:
        ck.Arm.from_model(arm.model, "gripper")
    assert "tool0" in info.value.available and "tool0" in str(info.value)
    with pytest.raises(ck.ShapeError, match=r"^q:"):
        arm.fk(np.zeros(5))
    with pytest.raises(ck.NonFiniteError, match=r"^q:"):
        arm.jacobian([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ck.InvalidArgumentError, match="model"):
        ck.Arm.from_model("ur5", "tool0")
    with pytest.raises(ck.InvalidArgumentError, match="tool_frame"):
        ck.Arm.from_model(arm.model, 3)  # type: ignore[arg-type]
    with pytest.raises(ck.CukekinError, match="URDF"):
        ck.Arm.from_urdf("<robot name='x'><link name='a'/><joint/></robot>", tool_frame="a")
    with pytest.raises(ck.InvalidArgumentError, match="urdf"):
        ck.Arm.from_urdf("/no/such/file.urdf", tool_frame="tool0")
    with pytest.raises(ck.InvalidArgumentError, match="urdf"):
        ck.Arm.from_urdf(42, tool_frame="tool0")  # type: ignore[arg-type]
    pose = arm.fk(np.zeros(6))
    bad = pose.copy()
    bad[0, 0] = 2.0
    with pytest.raises(ck.InvalidArgumentError, match="target"):
        arm.ik(bad)
    with pytest.raises(ck.ShapeError, match="target"):
        arm.ik(np.zeros((2, 5)))
    with pytest.raises(ck.ShapeError, match="q_near"):
        arm.ik(np.zeros((2, 3)), q_near=np.zeros((3, 6)))
    with pytest.raises(ck.InvalidArgumentError, match="weights"):
        arm.ik(pose, weights=[1, 1, 1, -1, 1, 1])
    with pytest.raises(ck.InvalidArgumentError, match="weights"):
        arm.ik(pose, weights=[0, 0, 0, 0, 0, 0])
    with pytest.raises(ck.InvalidArgumentError, match="seed"):
        arm.ik(pose, seed=-1)
    with pytest.raises(ck.InvalidArgumentError, match="max_iterations"):
        arm.ik(pose, max_iterations=1.5)
    with pytest.raises(ck.InvalidArgumentError, match="tolerance"):
        arm.ik(pose, tolerance=0)
    with pytest.raises(TypeError, match="positional"):  # the options are keyword-only
        arm.ik(pose, 3)  # type: ignore[call-arg]


def test_a_pin_other_than_the_one_built_against_is_refused(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(pin, "__version__", "0.0.1")
    with pytest.raises(ck.CukekinError, match=r"pin==4\.1\.0"):
        _pinocchio._load()


def test_pin_version_is_the_build_one() -> None:
    assert pin.__version__ == _pinocchio.pin_core.PINOCCHIO_VERSION
    assert _pinocchio.pin_core.__name__ == "cukekin._core.robot"


def test_a_dh_arm_gets_the_numerical_ik(arm: ck.CucumberArm) -> None:
    generic = ck.Arm(arm.dh)  # a D-H arm without the cucumber arm's closed form
    rng = np.random.default_rng(12)
    q = rng.uniform(generic.lower, generic.upper, (50, 4))
    targets = generic.fk(q)[:, :3, 3]
    solution = generic.ik(targets)
    assert isinstance(solution, ck.IKSolution) and solution.all_ok
    assert generic.within_limits(solution.q).all()
    np.testing.assert_allclose(generic.fk(solution.q)[:, :3, 3], targets, atol=1e-12)
