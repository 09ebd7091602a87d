"""The numerical IK's batches on one thread and on two, and its rotation rows near zero.

A batch starts a second thread only when each thread gets kGrainIK (16) targets or more
(src/core/pinocchio/arm.cpp): whatever the split, a target's answer is the same bits. The
rotation rows' Jacobian (rotation_jlog) switches to its series below 1e-4 rad: targets a
small rotation away from the seed converge from it on either side of the switch.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from tests.robots import robot_arm


@pytest.fixture(scope="module", params=["ur5", "panda"])
def arm(request: pytest.FixtureRequest) -> ck.Arm:
    return robot_arm(request.param)


def _goals(arm: ck.Arm, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    goal = np.array(arm.fk(rng.uniform(arm.lower, arm.upper, (count, arm.n))))
    goal[::5, :3, 3] *= 10.0  # out of reach: the full budget, the most uneven rows
    goal[3::7, 0, 3] = np.nan  # a row's own status, no start
    return goal


@pytest.mark.parametrize("count", [1, 15, 16, 17, 31, 32, 33, 47])
def test_one_thread_and_two_give_the_same_bits(
    arm: ck.Arm, count: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    goal = _goals(arm, count, count)
    monkeypatch.setenv("CUKEKIN_NUM_THREADS", "2")
    two = arm.ik(goal, seed=3, restarts=4)
    monkeypatch.setenv("CUKEKIN_NUM_THREADS", "1")
    one = arm.ik(goal, seed=3, restarts=4)
    for name in ("q", "status", "error", "iterations", "attempts"):
        np.testing.assert_array_equal(getattr(one, name), getattr(two, name), err_msg=name)
    assert (np.asarray(one.status)[3::7] == ck.IKStatus.NON_FINITE).all()


@pytest.mark.parametrize("angle", [0.0, 1e-7, 3e-6, 9e-5, 1.1e-4, 1e-3])
def test_a_small_rotation_from_the_seed_converges(arm: ck.Arm, angle: float) -> None:
    rng = np.random.default_rng(11)
    # Away from the limits (a tenth of each range), so that the rotated goal's solution, a
    # small motion from q0, lies inside them too.
    span = arm.upper - arm.lower
    q0 = rng.uniform(arm.lower + 0.1 * span, arm.upper - 0.1 * span, (60, arm.n))
    # and away from singular configurations, where a small motion of the goal may need a
    # large one of the joints.
    smallest = np.linalg.svd(np.asarray(arm.jacobian(q0)), compute_uv=False).min(axis=-1)
    q0 = q0[smallest > 0.05][:20]
    assert len(q0) == 20
    goal = np.array(arm.fk(q0))
    for row in goal:
        axis = rng.normal(size=3)
        row[:3, :3] = row[:3, :3] @ pin.exp3(angle * axis / np.linalg.norm(axis))
        row[:3, 3] += 1e-5  # angle 0: the first Jacobian is taken at a rotation error of 0
    solution = arm.ik(goal, seed=0, q_near=q0, restarts=0)
    assert np.asarray(solution.ok).all()
    assert (np.asarray(solution.error) <= 1e-12).all()
    assert np.asarray(arm.within_limits(solution.q)).all()
    # A Newton step from this close converges at once: a few iterations, never the budget.
    assert (np.asarray(solution.iterations) <= 6).all(), solution.iterations


def test_a_half_turn_from_the_seed_gives_a_status_and_no_nan(arm: ck.Arm) -> None:
    # The rotation error's near-pi branch (Pinocchio's log3 and Jlog3) from the first step.
    rng = np.random.default_rng(12)
    q0 = rng.uniform(arm.lower, arm.upper, (10, arm.n))
    goal = np.array(arm.fk(q0))
    goal[:, :3, :3] = goal[:, :3, :3] @ pin.exp3(np.array([np.pi, 0.0, 0.0]))
    solution = arm.ik(goal, seed=0, q_near=q0, restarts=2)
    ok = np.asarray(solution.ok)
    assert np.isfinite(np.asarray(solution.q)[ok]).all()
    assert np.isnan(np.asarray(solution.q)[~ok]).all()
    assert np.isfinite(np.asarray(solution.error)).all()
    assert (np.asarray(solution.error)[ok] <= 1e-12).all()
