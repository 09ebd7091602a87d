"""Review rev-ik5: the numerical IK's statuses, the fast chain against Pinocchio, the batches' edges.

Each test names the defect it pins (a wrong answer before the fix) or the attack that held.
"""

from __future__ import annotations

import numpy as np
import pytest

import cukekin as ck
from tests.robots import robot_arm

_PATHS = {
    "chain": {},
    # A zero equality row changes no error and no step, but takes Pinocchio's path (solve_one).
    "pinocchio": {"equality": "zero"},
}


def _options(arm: ck.Arm, path: str) -> dict[str, object]:
    if path == "pinocchio":
        return {"equality": (np.zeros((1, arm.n)), np.zeros(1))}
    return {}


@pytest.mark.parametrize("path", sorted(_PATHS))
def test_a_joint_that_does_not_carry_the_frame_never_decides_the_status(path: str) -> None:
    """Defect: a Panda's finger (q[7], not on panda_hand's chain) at its lower limit of 0
    (the neutral configuration's value) made unreached targets JOINT_LIMIT instead of
    OUT_OF_REACH: final_status read every bounded joint of the model. The status of a target
    must not depend on the q_near of a joint that cannot move the frame."""
    arm = robot_arm("panda")
    rng = np.random.default_rng(0)
    goal = np.array(arm.fk(rng.uniform(arm.lower, arm.upper, (120, arm.n))))
    goal[:, :3, 3] *= 1.6  # mostly beyond the arm's reach, many inside its reach bound
    middle = np.tile((arm.lower + arm.upper) / 2, (len(goal), 1))
    on_limit, inside = middle.copy(), middle.copy()
    on_limit[:, 7] = arm.lower[7]
    inside[:, 7] = 0.5 * (arm.lower[7] + arm.upper[7])
    options = _options(arm, path)
    a = arm.ik(goal, seed=0, restarts=0, q_near=on_limit, **options)
    b = arm.ik(goal, seed=0, restarts=0, q_near=inside, **options)
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_array_equal(a.error, b.error)
    assert (np.asarray(a.status) == ck.IKStatus.OUT_OF_REACH).sum() > 50
