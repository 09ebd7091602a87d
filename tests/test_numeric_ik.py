"""Numerical IK on Pinocchio: generic, seeded, honest about convergence; analytic cross-check."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from tests.conftest import LOWER, UPPER
from tests.robots import ur5_model


@pytest.fixture(scope="module")
def ur5() -> object:
    return ur5_model()


def test_se3_target_on_an_example_robot_data_arm(ur5: object) -> None:
    rng = np.random.default_rng(7)
    data = ur5.createData()  # type: ignore[attr-defined]
    frame = ur5.getFrameId("tool0")  # type: ignore[attr-defined]
    for _ in range(5):
        q_true = rng.uniform(-3, 3, 6)
        pin.framesForwardKinematics(ur5, data, q_true)
        goal = data.oMf[frame].copy()
        result = ck.numeric_ik(ur5, goal.homogeneous, "tool0", seed=2)
        assert result.converged and result.residual <= 1e-12
        pin.framesForwardKinematics(ur5, data, result.q)
        np.testing.assert_allclose(data.oMf[frame].homogeneous, goal.homogeneous, atol=1e-11)


def test_position_target_and_limits(ur5: object) -> None:
    result = ck.numeric_ik(ur5, [0.3, 0.2, 0.4], "tool0")
    assert result.converged
    lower = np.array(ur5.lowerPositionLimit)  # type: ignore[attr-defined]
    upper = np.array(ur5.upperPositionLimit)  # type: ignore[attr-defined]
    assert np.all(result.q >= lower) and np.all(result.q <= upper)


def test_seed_makes_it_reproducible(arm: ck.CucumberArm) -> None:
    a = arm.numeric_ik([0.7, 0.2, 0.67], q0=np.zeros(4), seed=5)
    b = arm.numeric_ik([0.7, 0.2, 0.67], q0=np.zeros(4), seed=5)
    np.testing.assert_array_equal(a.q, b.q)
    assert a.iterations == b.iterations


def test_unreachable_does_not_converge_and_strict_raises(arm: ck.CucumberArm) -> None:
    result = arm.numeric_ik([3.0, 0.0, 0.0], restarts=2, max_iterations=30)
    assert not result.converged and result.residual > 1.0
    assert result.attempts == 3 and 0 < result.iterations <= 3 * 30
    assert np.isnan(result.q).all()  # no NaN-free answer that is not one
    with pytest.raises(ck.IKNotConverged) as info:
        arm.numeric_ik([3.0, 0.0, 0.0], restarts=1, max_iterations=20, strict=True)
    assert info.value.iterations > 0


def test_bad_input(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.FrameNotFound) as info:
        ck.numeric_ik(arm.model, [0.5, 0, 0.5], "gripper")
    assert "tool" in info.value.available
    with pytest.raises(ck.InvalidArgumentError, match="model"):
        ck.numeric_ik("arm", [0.5, 0, 0.5], "tool")
    with pytest.raises(ck.ShapeError, match="target"):
        ck.numeric_ik(arm.model, [0.5, 0.5], "tool")
    with pytest.raises(ck.ShapeError, match="q0"):
        ck.numeric_ik(arm.model, [0.5, 0, 0.5], "tool", q0=[0.0])
    with pytest.raises(ck.InvalidArgumentError, match="tolerance"):
        ck.numeric_ik(arm.model, [0.5, 0, 0.5], "tool", tolerance=0.0)
    with pytest.raises(ck.InvalidArgumentError, match="restarts"):
        ck.numeric_ik(arm.model, [0.5, 0, 0.5], "tool", restarts=-1)
    with pytest.raises(ck.ShapeError, match="equality"):
        ck.numeric_ik(arm.model, [0.5, 0, 0.5], "tool", equality=([[1.0, 1.0, 1.0, 1.0]], [0, 1]))
    with pytest.raises(ck.InvalidArgumentError, match="frame"):
        ck.numeric_ik(arm.model, [0.5, 0, 0.5], 10_000)


def test_analytic_ik_agrees_with_the_batched_numerical_ik(arm: ck.CucumberArm) -> None:
    rng = np.random.default_rng(11)
    q = rng.uniform(LOWER, UPPER, (400, 4))
    for pitch in (0.0, 0.3):
        q[:, 3] = pitch - q[:, 1] - q[:, 2]
        inside = arm.within_limits(q) & (np.abs(q[:, 2]) >= 1e-3)  # away from the elbow fold
        targets = arm.tool_position(q[inside])
        analytic = arm.ik(targets, pitch=pitch, q_near=q[inside])
        numeric = ck.solve_ik(
            arm, targets, equality=([[0.0, 1.0, 1.0, 1.0]], [pitch]), q_near=q[inside] + 0.05
        )
        both = np.asarray(analytic.ok) & np.asarray(numeric.ok)
        assert both.mean() > 0.99
        np.testing.assert_allclose(numeric.q[both], analytic.q[both], rtol=0, atol=1e-8)
        np.testing.assert_allclose(numeric.q[both][:, 1:].sum(axis=1), pitch, atol=1e-12)


def test_pose_target_as_se3_and_index_frame(ur5: object) -> None:
    frame = ur5.getFrameId("tool0")  # type: ignore[attr-defined]
    data = ur5.createData()  # type: ignore[attr-defined]
    pin.framesForwardKinematics(ur5, data, np.full(6, 0.4))
    goal = data.oMf[frame].copy()
    result = ck.numeric_ik(ur5, goal, frame)
    assert result.converged and result.q.flags.writeable is False


def test_issue_10_item_12_inputs_are_cukekin_errors(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="seed"):
        ck.numeric_ik(arm.model, [0.5, 0, 0.5], "tool", seed=-1)
    with pytest.raises(ck.InvalidArgumentError, match="seed"):
        ck.numeric_ik(arm.model, [0.5, 0, 0.5], "tool", seed=2**64)
    for bad in (5, ([1.0],), ([[1.0, 1.0, 1.0, 1.0]], [0.0], [1.0]), "ab", ([["a"]], [0.0])):
        with pytest.raises(ck.InvalidArgumentError, match="equality"):
            ck.numeric_ik(arm.model, [0.5, 0, 0.5], "tool", equality=bad)
    with pytest.raises(ck.NonFiniteError, match="equality"):
        ck.numeric_ik(arm.model, [0.5, 0, 0.5], "tool", equality=([[np.nan, 1, 1, 1]], [0.0]))
    with pytest.raises(ck.NonFiniteError, match="target"):
        ck.numeric_ik(arm.model, [np.nan, 0, 0.5], "tool")
    with pytest.raises(ck.InvalidArgumentError, match="frame"):
        ck.numeric_ik(arm.model, [0.5, 0, 0.5], True)


def test_result_validates_its_fields() -> None:
    q = np.zeros(4)
    result = ck.NumericIKResult(q, np.bool_(True), 1e-13, np.int64(3), 1)  # type: ignore[arg-type]
    q[0] = 1.0
    assert result.q[0] == 0.0 and result.converged is True and result.iterations == 3
    unconverged = ck.NumericIKResult(np.full(4, np.nan), False, float("inf"), 30, 1)
    assert unconverged.residual == float("inf")  # the error overflowed: not a solution
    with pytest.raises(ck.NonFiniteError, match=r"^q: "):
        ck.NumericIKResult(np.full(4, np.nan), True, 1e-13, 3, 1)
    with pytest.raises(ck.InvalidArgumentError, match=r"^converged: "):
        ck.NumericIKResult(q, 1, 1e-13, 3, 1)  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match=r"^residual: "):
        ck.NumericIKResult(q, True, -1.0, 3, 1)
    with pytest.raises(ck.InvalidArgumentError, match=r"^iterations: "):
        ck.NumericIKResult(q, True, 1e-13, 3.0, 1)  # type: ignore[arg-type]
    for angles in (q, [np.nan, 0.0, 0.0, 0.0]):  # unconverged: q all NaN (the fuzz found it)
        with pytest.raises(ck.InvalidArgumentError, match=r"^converged: .*NaN"):
            ck.NumericIKResult(np.array(angles), False, 1.0, 3, 1)


def test_equality_rows_follow_the_pose_rows(arm: ck.CucumberArm) -> None:
    """A pose target with an equality row: the rotation error keeps all three rows.

    The arm cannot roll its tool about the approach axis (x): a goal rolled by 0.2 rad
    is out of reach by exactly 0.2 rad, and the best end says so (the error rows once
    overlapped the equality row, leaving one row unset: 0.216, or inf when it held NaN).
    """
    q = np.array([0.3, 0.6, -0.8, 0.2])
    goal = arm.fk(q)
    goal[:3, :3] = goal[:3, :3] @ pin.exp3(np.array([0.2, 0.0, 0.0]))
    wrist = ([[0.0, 1.0, 1.0, 1.0]], [0.0])
    for _ in range(20):  # an unset row held whatever the allocator left there
        solution = ck.solve_ik(arm, goal[None], equality=wrist)
        assert not solution.ok[0]
        np.testing.assert_allclose(solution.error, [0.2], atol=1e-9)
    reachable = ck.solve_ik(arm, arm.fk(q)[None], equality=wrist)
    assert reachable.ok[0] and abs(reachable.q[0, 1:].sum()) < 1e-12
