"""Review of plan_path and the single-configuration free (task rev-plan): regressions."""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck


def _planar(limit: float | None) -> ck.Arm:
    """Three revolute z joints 10 cm apart; ``limit``: +-limit, None: Pinocchio's default."""
    model = pin.Model()
    parent = 0
    for name in ("j1", "j2", "j3"):
        placement = pin.SE3(np.eye(3), np.array([0.1, 0.0, 0.0]))
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, name)
        model.appendBodyToJoint(parent, pin.Inertia.Identity(), pin.SE3.Identity())
    if limit is not None:
        model.lowerPositionLimit[:] = -limit
        model.upperPositionLimit[:] = limit
    tool = pin.SE3(np.eye(3), np.array([0.1, 0.0, 0.0]))
    model.addFrame(pin.Frame("tool", parent, 0, tool, pin.FrameType.OP_FRAME))
    return ck.Arm.from_model(model, "tool")


@pytest.mark.parametrize("limit", [None, 1e300, np.pi])
def test_plan_path_samples_joints_whose_limits_are_none_or_huge_in_one_turn(
    limit: float | None,
) -> None:
    # Pinocchio's joints without limits have +-DBL_MAX: the sampling box's width was inf
    # and every sample NaN (1e300: samples 1e300 away), so an easy detour was never found.
    scene = ck.Scene()
    scene.add_sphere([0.3, 0.12, 0.0], 0.01)
    checker = ck.CollisionChecker(_planar(limit), scene, self_collision=False)
    start, goal = np.zeros(3), np.array([1.0, 0.0, 0.0])
    assert not checker.check_segment(start, goal).ok
    path = ck.plan_path(checker, start, goal, timeout=5.0, seed=0)
    assert checker.free(path).all()


def test_box_of_one_sided_limits_stays_inside_them() -> None:
    from cukekin.collision._planner import _box

    lower = np.array([-np.inf, -1.0, -np.finfo(float).max, -2.0, -1e300])
    upper = np.array([-4.0, np.inf, np.finfo(float).max, 2.0, 0.5])
    low, high = _box(lower, upper)
    np.testing.assert_allclose(low, [-4.0 - 2 * np.pi, -1.0, -np.pi, -2.0, 0.5 - 2 * np.pi])
    np.testing.assert_allclose(high, [-4.0, -1.0 + 2 * np.pi, np.pi, 2.0, 0.5])
    assert (low >= lower).all() and (high <= upper).all() and (low < high).all()


def test_the_shared_single_result_of_free_cannot_be_made_writeable() -> None:
    # free(q) of one configuration returns one of two shared 0-d arrays: a caller that set
    # flags.writeable = True and wrote to it changed every later answer of every checker.
    checker = ck.CollisionChecker(ck.CucumberArm(), ck.plant_row(plants=1).scene)
    blocked = np.array([0.0, 0.3, -0.6, 0.3])
    result = checker.free(blocked)
    assert not result and not result.flags.writeable
    with pytest.raises(ValueError, match="WRITEABLE"):
        result.flags.writeable = True
    assert not checker.free(blocked)
    assert not checker.free(blocked.tolist())


def test_a_search_stopped_by_full_trees_says_so_not_the_timeout() -> None:
    # Steps of nanoradians fill the trees' 2**23 coordinates in seconds: the message said
    # "no path found within the timeout of 60 s" after 3 s, and advised a longer timeout.
    scene = ck.Scene()
    scene.add_sphere([0.3, 0.12, 0.0], 0.01)
    checker = ck.CollisionChecker(_planar(np.pi), scene, self_collision=False)
    started = time.perf_counter()
    with pytest.raises(ck.PlanningFailed, match="filled their 8388608 coordinates") as info:
        ck.plan_path(checker, np.zeros(3), [1.0, 0.0, 0.0], timeout=60.0, step=1e-9)
    assert time.perf_counter() - started < 50.0
    assert "raise step" in str(info.value) and "timeout of" not in str(info.value)


def test_the_failure_report_past_the_deadline_computes_one_clearance(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The report's first batch of 8 clearances ran after the deadline ("microseconds"):
    # on the Panda's meshes 44 ms, so timeout=0.01 returned after 50-70 ms.
    from cukekin.collision import _planner

    checker = ck.CollisionChecker(ck.CucumberArm(), ck.plant_row(plants=1).scene)
    rows: list[int] = []
    clearance = checker._clearance

    def counted(q: np.ndarray) -> object:
        rows.append(len(q))
        return clearance(q)

    monkeypatch.setattr(checker, "_clearance", counted)
    refused = np.tile([0.0, 0.3, -0.6, 0.3], (64, 1))
    pair, share, _ = _planner._blocking_pair(checker, refused, time.perf_counter() - 1.0)
    assert rows == [1] and pair is not None and "in 1 of 1" in share
    rows.clear()
    _planner._blocking_pair(checker, refused, time.perf_counter() + 60.0)
    assert rows == [1] + [8] * 7 + [7]  # the newest alone (its cost measured), then batches


def test_plan_path_refuses_an_arm_with_a_continuous_joint() -> None:
    # A continuous joint that moves no shape passed the sweep bounds' check: its (cos, sin)
    # were sampled in [-pi, pi]^2 and interpolated, and the path held waypoints of norm 0.83
    # that the arm itself refuses.
    model = pin.Model()
    parent = 0
    joints = ((pin.JointModelRZ(), "a"), (pin.JointModelRZ(), "b"), (pin.JointModelRUBZ(), "spin"))
    for joint, name in joints:
        parent = model.addJoint(parent, joint, pin.SE3(np.eye(3), np.array([0.1, 0, 0])), name)
        model.appendBodyToJoint(parent, pin.Inertia.Identity(), pin.SE3.Identity())
    model.lowerPositionLimit[:2] = -np.pi
    model.upperPositionLimit[:2] = np.pi
    tool = pin.SE3(np.eye(3), np.array([0.1, 0.0, 0.0]))
    model.addFrame(pin.Frame("tool", parent, 0, tool, pin.FrameType.OP_FRAME))
    scene = ck.Scene()
    scene.add_sphere([0.3, 0.12, 0.0], 0.01)
    checker = ck.CollisionChecker(ck.Arm.from_model(model, "tool"), scene, self_collision=False)
    with pytest.raises(ck.InvalidArgumentError, match=r"checker.*'spin'"):
        ck.plan_path(checker, [0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 1.0], timeout=2.0)
