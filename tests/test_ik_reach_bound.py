"""The numerical IK's reach bound: a goal no configuration can reach spends no iteration.

The bound (src/core/pinocchio/arm.cpp, ``ChainIK::reach_bound``) is a sphere about the
chain's first joint holding the frame's origin for every configuration; it is recomputed
here from Pinocchio's model, checked against Pinocchio's FK of random configurations, and
the IK is held to it on both sides: beyond it (with a margin) every goal is
``OUT_OF_REACH`` after its first start and no iteration, with an error at least its
distance past the bound; inside it the full budget runs as before.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from tests.reference_kinematics import model_configurations
from tests.robots import robot_arm
from tests.urdf_cases import random_urdfs


def _bound(arm: ck.Arm) -> tuple[np.ndarray, float]:
    """(centre [m], radius [m]) of the sphere, from Pinocchio's placements (revolute chains)."""
    model = arm.model
    frame = model.frames[arm.tool_frame_id]
    support = list(model.supports[frame.parentJoint])[1:]  # base to tip, no universe
    centre = np.asarray(model.jointPlacements[support[0]].translation)
    lengths = [np.linalg.norm(model.jointPlacements[j].translation) for j in support[1:]]
    return centre, float(sum(lengths) + np.linalg.norm(frame.placement.translation))


@pytest.fixture(scope="module", params=["ur5", "panda"])
def arm(request: pytest.FixtureRequest) -> ck.Arm:
    return robot_arm(request.param)


def test_the_bound_holds_the_frame_for_random_configurations(arm: ck.Arm) -> None:
    centre, radius = _bound(arm)
    rng = np.random.default_rng(5)
    q = rng.uniform(arm.lower, arm.upper, (4000, arm.n))
    reach = np.linalg.norm(np.asarray(arm.fk(q))[:, :3, 3] - centre, axis=-1)
    assert reach.max() <= radius
    assert reach.max() > 0.6 * radius  # not vacuous: the sphere is near the arm's reach


@settings(max_examples=30, deadline=None)
@given(
    st.floats(1.0 + 1e-6, 1e6),
    st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(
        lambda v: float(np.linalg.norm(v)) > 1e-3
    ),
    st.booleans(),
    st.sampled_from([{}, {"seed_bank": 0}, {"restarts": 3, "max_iterations": 7}]),
)
def test_a_goal_beyond_the_bound_spends_no_iteration(
    arm: ck.Arm, scale: float, direction: list[float], pose: bool, options: dict[str, int]
) -> None:
    centre, radius = _bound(arm)
    unit = np.asarray(direction) / np.linalg.norm(direction)
    position = centre + unit * (radius * scale + 1e-6)
    goal: np.ndarray = position
    if pose:
        goal = np.asarray(arm.fk(np.zeros(arm.n))).copy()
        goal[:3, 3] = position
    solution = arm.ik(goal[None], **options)  # type: ignore[arg-type]
    assert solution.status[0] == ck.IKStatus.OUT_OF_REACH  # never JOINT_LIMIT
    assert solution.iterations[0] == 0 and solution.attempts[0] == 1
    assert np.isnan(solution.q[0]).all() and np.isnan(solution.residual[0])
    # The error reported is the first start's: at least the distance past the bound.
    assert solution.error[0] >= np.linalg.norm(position - centre) - radius - 1e-9
    with pytest.raises(ck.UnreachableTarget):
        arm.ik(goal, strict=True, **options)


def test_a_goal_inside_the_bound_still_spends_its_budget(arm: ck.Arm) -> None:
    centre, radius = _bound(arm)
    # Inside the sphere, out of the arm's reach (which is less than the bound's), on a
    # horizontal from the first joint.
    goal = centre + np.array([0.98 * radius, 0.0, 0.0])
    solution = arm.ik(goal[None], restarts=4, max_iterations=12)
    assert solution.status[0] == ck.IKStatus.OUT_OF_REACH
    assert solution.attempts[0] == 5 and 0 < solution.iterations[0] <= 12 * 5


def test_a_masked_position_axis_turns_the_bound_off(arm: ck.Arm) -> None:
    """A zero weight frees that axis: z = 100 m is no obstacle to x and y."""
    home = np.asarray(arm.fk(np.zeros(arm.n)))[:3, 3]
    goal = np.array([home[0], home[1], 100.0])
    solution = arm.ik(goal[None], weights=[True, True, False])
    assert solution.status[0] == ck.IKStatus.OK
    reached = np.asarray(arm.fk(solution.q))[0, :3, 3]
    np.testing.assert_allclose(reached[:2], home[:2], atol=1e-10)


def test_pinocchio_agrees_on_the_first_starts_error(arm: ck.Arm) -> None:
    """The error of a beyond-bound goal is that of its start, the neutral one without a bank."""
    centre, radius = _bound(arm)
    goal = centre + np.array([0.0, 3.0 * radius, 0.0])
    solution = arm.ik(goal[None], seed_bank=0)
    q0 = np.clip(pin.neutral(arm.model), arm.lower, arm.upper)
    reached = np.asarray(arm.fk(q0))[:3, 3]
    np.testing.assert_allclose(solution.error[0], np.linalg.norm(reached - goal), rtol=1e-12)


def _model_bound(model: pin.Model, frame_id: int) -> tuple[np.ndarray, float, bool]:
    """(centre, radius, whether the chain IK runs) of a random chain, prismatic included."""
    frame = model.frames[frame_id]
    support = list(model.supports[frame.parentJoint])[1:]
    centre = np.asarray(model.jointPlacements[support[0]].translation)
    radius = float(np.linalg.norm(frame.placement.translation))
    chain = True
    for k, j in enumerate(support):
        name = model.joints[j].shortname()
        if k > 0:
            radius += float(np.linalg.norm(model.jointPlacements[j].translation))
        if (
            "RUB" in name or "Unbounded" in name
        ):  # continuous: Pinocchio's generic loop, which has no bound
            chain = False
        elif "JointModelP" in name:
            i = model.joints[j].idx_q
            radius += max(abs(model.lowerPositionLimit[i]), abs(model.upperPositionLimit[i]))
    return centre, radius, chain


@settings(max_examples=40, deadline=None)
@given(random_urdfs(), st.integers(0, 2**32 - 1))
def test_random_chains_are_inside_their_bound_and_beyond_it_spend_nothing(
    urdf: str, seed: int
) -> None:
    model = pin.buildModelFromXML(urdf)
    if model.nq == 0:
        return
    arm = ck.Arm.from_urdf(urdf, tool_frame="tool")
    centre, radius, chain = _model_bound(model, model.getFrameId("tool"))
    q = model_configurations(model, 200, seed)
    reach = np.linalg.norm(np.asarray(arm.fk(q))[:, :3, 3] - centre, axis=-1)
    assert reach.max() <= radius * (1 + 1e-12) + 1e-12
    goal = centre + np.array([0.0, 0.0, 2.0 * radius + 1.0])
    solution = arm.ik(goal[None], restarts=2, max_iterations=10)
    assert solution.status[0] in (ck.IKStatus.OUT_OF_REACH, ck.IKStatus.JOINT_LIMIT)
    if chain:
        assert solution.status[0] == ck.IKStatus.OUT_OF_REACH
        assert solution.iterations[0] == 0 and solution.attempts[0] == 1


def test_a_goal_near_the_largest_double_is_out_of_reach_at_once(arm: ck.Arm) -> None:
    """Its distance overflows to infinity: still beyond, still no iteration, no NaN q."""
    goal = np.array([[1e308, -1e308, 1e308], [1e300, 0.0, 0.0]])
    solution = arm.ik(goal)
    assert list(solution.status) == [ck.IKStatus.OUT_OF_REACH] * 2
    assert list(solution.iterations) == [0, 0] and np.isnan(solution.q).all()
