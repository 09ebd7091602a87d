"""The paper's closed-form IK: exact, every branch, statuses, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import cukekin as ck
from tests.conftest import LOWER, UPPER, constrained_q

PAPER_TARGET = np.array([0.700, 0.200, 0.670])  # m, the paper's experiment 1
PAPER_ANGLES = np.array([15.95, 55.82, -33.48, -22.34])  # deg


def test_paper_worked_example(arm: ck.CucumberArm) -> None:
    solution = arm.ik(PAPER_TARGET)
    assert solution.ok and solution.status == ck.IKStatus.OK
    np.testing.assert_allclose(np.degrees(solution.q), PAPER_ANGLES, atol=0.01)
    assert solution.residual < 1e-15


def test_paper_prints_668_but_its_angles_give_670(arm: ck.CucumberArm) -> None:
    tip = arm.tool_position(np.radians(PAPER_ANGLES))
    assert abs(tip[2] - 0.670) < 2e-4 and abs(tip[2] - 0.668) > 1.5e-3
    assert abs(math.degrees(arm.ik([0.7, 0.2, 0.668]).q[1]) - 56.09) < 0.01


@given(constrained_q())
def test_fk_of_ik_is_the_target(q: np.ndarray) -> None:
    arm = ck.CucumberArm()
    target = arm.tool_position(q)
    solution = arm.ik(target)
    assert solution.ok
    np.testing.assert_allclose(arm.tool_position(solution.q), target, rtol=0, atol=1e-12)
    assert solution.residual <= 1e-12


@given(constrained_q())
def test_ik_of_fk_is_the_configuration(q: np.ndarray) -> None:
    assume(abs(q[2]) >= 1e-3)
    arm = ck.CucumberArm()
    solution = arm.ik(arm.tool_position(q))
    np.testing.assert_allclose(solution.q, q, rtol=0, atol=1e-9)


@given(st.floats(-0.6, 0.6), st.data())
def test_pitch_is_honoured(pitch: float, data: st.DataObject) -> None:
    arm = ck.CucumberArm()
    q = data.draw(constrained_q(pitch))
    assume(arm.within_limits(q))
    target = arm.tool_position(q)
    solution = arm.ik(target, pitch=pitch)
    assert solution.ok
    assert abs(solution.q[1:].sum() - pitch) < 1e-14
    np.testing.assert_allclose(arm.tool_position(solution.q), target, atol=1e-12)
    tool_x_axis = arm.fk(solution.q)[:3, 0]
    assert abs(math.asin(tool_x_axis[2]) - pitch) < 1e-12  # tilted up by pitch


@given(constrained_q())
def test_analytic_agrees_with_numerical_ik(q: np.ndarray) -> None:
    assume(abs(q[2]) >= 1e-3)
    arm = ck.CucumberArm()
    target = arm.tool_position(q)
    analytic = arm.ik(target)
    numeric = arm.numeric_ik(target, q0=np.clip(q + 0.05, LOWER, UPPER), seed=1)
    assert numeric.converged
    np.testing.assert_allclose(numeric.q, analytic.q, rtol=0, atol=1e-8)


@pytest.mark.parametrize("shape", [(1,), (7,), (3, 5), (70_001,)])
def test_batch_equals_single(arm: ck.CucumberArm, shape: tuple[int, ...]) -> None:
    rng = np.random.default_rng(3)
    n = int(np.prod(shape))
    q = np.column_stack(
        [rng.uniform(LOWER[0], UPPER[0], n), rng.uniform(0, 1.5, n), rng.uniform(-1.5, 0, n)]
    )
    q = np.column_stack([q, -(q[:, 1] + q[:, 2])])
    targets = arm.tool_position(q).reshape(*shape, 3)
    targets.reshape(-1, 3)[::97] = [2.0, 0.0, 0.0]  # some unreachable rows
    batch = arm.ik(targets)
    assert batch.q.shape == (*shape, 4) and batch.status.shape == shape
    flat_t, flat_q, flat_s = targets.reshape(-1, 3), batch.q.reshape(-1, 4), batch.status.ravel()
    for i in range(0, n, max(1, n // 200)):
        single = arm.ik(flat_t[i])
        assert single.status == flat_s[i]
        # numpy's SIMD atan2 and libm's may differ in the last bit
        np.testing.assert_allclose(flat_q[i], single.q, rtol=0, atol=4e-16)


def test_scalar_target_shapes(arm: ck.CucumberArm) -> None:
    for target in (PAPER_TARGET, PAPER_TARGET.tolist(), tuple(PAPER_TARGET), PAPER_TARGET[None]):
        solution = arm.ik(target)
        assert solution.q.shape == (*np.shape(target)[:-1], 4)
        np.testing.assert_allclose(solution.q.reshape(-1)[:4], arm.ik(PAPER_TARGET).q, atol=4e-16)


@pytest.mark.parametrize(
    ("target", "status"),
    [
        ([2.0, 0.0, 0.3], ck.IKStatus.OUT_OF_REACH),
        ([0.9, 0.0, 0.27], ck.IKStatus.OUT_OF_REACH),
        ([-0.6, 0.1, 0.5], ck.IKStatus.JOINT_LIMIT),  # behind the waist's +-90 deg
        ([0.3, 0.0, 1.3], ck.IKStatus.OUT_OF_REACH),
        ([0.5, 0.0, -0.3], ck.IKStatus.JOINT_LIMIT),  # needs the shoulder below 0
        ([math.nan, 0.0, 0.5], ck.IKStatus.NON_FINITE),
        ([0.5, math.inf, 0.5], ck.IKStatus.NON_FINITE),
        ([1e300, 1e300, 1e300], ck.IKStatus.OUT_OF_REACH),
    ],
)
def test_unsolvable_targets_are_never_ok(
    arm: ck.CucumberArm, target: list[float], status: ck.IKStatus
) -> None:
    for solution in (arm.ik(np.array(target)), arm.ik([target, PAPER_TARGET])):
        first = np.asarray(solution.status).reshape(-1)[0]
        assert first == status
        assert not np.asarray(solution.ok).reshape(-1)[0]
        assert np.isnan(solution.q.reshape(-1, 4)[0]).all()
        assert np.isnan(np.asarray(solution.residual).reshape(-1)[0])
    assert arm.ik([target, PAPER_TARGET]).ok[1]  # a bad row does not spoil the batch


def test_strict_names_the_joint_and_limit(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.UnreachableTarget) as info:
        arm.ik([0.5, 0.0, -0.3], strict=True)
    assert info.value.joint == "shoulder"
    assert info.value.limit == (0.0, math.pi / 2)
    assert "shoulder" in str(info.value)
    with pytest.raises(ck.UnreachableTarget, match="annulus"):
        arm.ik([[0.7, 0.2, 0.67], [3.0, 0.0, 0.0]], strict=True)
    with pytest.raises(ck.UnreachableTarget, match="not finite"):
        arm.ik([math.nan, 0, 0], strict=True)
    assert arm.ik(PAPER_TARGET, strict=True).ok


def test_joint_limit_rows_are_not_clipped(arm: ck.CucumberArm) -> None:
    q = np.radians([0.0, -5.0, -20.0, 25.0])  # shoulder below its limit
    solution = arm.ik(arm.tool_position(q))
    assert solution.status == ck.IKStatus.JOINT_LIMIT
    assert np.isnan(solution.q).all()


NEAR_TARGET = np.array([0.25, 0.1, 0.6])  # close enough for all four branches


def test_all_branches(arm: ck.CucumberArm) -> None:
    wide = ck.CucumberArm(lower=(-2 * math.pi,) * 4, upper=(2 * math.pi,) * 4)
    branches = wide.ik_all(NEAR_TARGET)
    assert branches.q.shape == (4, 4) and branches.status.shape == (4,)
    assert branches.ok.all()
    for k, (waist, elbow) in enumerate(ck.IK_BRANCHES):
        q = branches.q[k]
        np.testing.assert_allclose(wide.tool_position(q), NEAR_TARGET, atol=1e-12)
        assert np.sign(q[2]) == elbow
        assert abs(q[1:].sum()) < 1e-14
        assert (abs(q[0]) < math.pi / 2) == (waist > 0)
    assert len({tuple(np.round(q, 6)) for q in branches.q}) == 4
    limited = arm.ik_all(PAPER_TARGET)  # the back branches cannot stretch that far
    np.testing.assert_array_equal(
        limited.status, [ck.IKStatus.OK, ck.IKStatus.JOINT_LIMIT] + [ck.IKStatus.OUT_OF_REACH] * 2
    )


def test_q_near_picks_the_nearest_valid_branch() -> None:
    wide = ck.CucumberArm(lower=(-2 * math.pi,) * 4, upper=(2 * math.pi,) * 4)
    branches = wide.ik_all(NEAR_TARGET).q
    for k in range(4):
        near = branches[k] + 0.01
        np.testing.assert_allclose(wide.ik(NEAR_TARGET, q_near=near).q, branches[k], atol=1e-15)
        batch = wide.ik(np.tile(NEAR_TARGET, (3, 1)), q_near=near)
        np.testing.assert_allclose(batch.q, np.tile(branches[k], (3, 1)), atol=4e-16)


def test_base_axis_is_singular_with_a_defined_waist() -> None:
    arm = ck.CucumberArm(
        lower=(-math.pi / 2, -math.pi, -math.pi, -math.pi),
        upper=(math.pi / 2, math.pi, math.pi, math.pi),
    )
    target = np.array([0.0, -0.0, 0.6])
    for solution in (arm.ik(target), arm.ik(target[None])):
        assert (solution.status == ck.IKStatus.SINGULAR).all() and solution.ok.all()
        assert (solution.q[..., 0] == 0.0).all()
        assert (solution.residual < 1e-15).all()
    near = arm.ik(target, q_near=[0.4, 0.0, 0.0, 0.0])
    assert near.q[0] == 0.4 and near.status == ck.IKStatus.SINGULAR
    near_batch = arm.ik(target[None], q_near=[[0.4, 0.0, 0.0, 0.0]])
    assert near_batch.q[0, 0] == 0.4


@given(st.floats(LOWER[0], UPPER[0]), st.floats(0.0, math.pi / 2))
def test_straight_elbow_on_the_boundary_is_reached(t1: float, t2: float) -> None:
    arm = ck.CucumberArm()
    q = np.array([t1, t2, 0.0, -t2])
    target = arm.tool_position(q)
    for solution in (arm.ik(target), arm.ik(target[None])):
        assert solution.ok.all()
        assert (solution.residual <= 1e-12).all()
        np.testing.assert_allclose(solution.q.reshape(4), q, atol=1e-7)  # sqrt(eps) conditioning


def test_limits_exactly_and_rounding_beyond(arm: ck.CucumberArm) -> None:
    q = np.array([UPPER[0], 0.5, LOWER[2] + 0.6, -(0.5 + LOWER[2] + 0.6)])
    solution = arm.ik(arm.tool_position(q))
    assert solution.ok and arm.within_limits(solution.q)


def test_solution_is_read_only(arm: ck.CucumberArm) -> None:
    solution = arm.ik(np.tile(PAPER_TARGET, (2, 1)))
    with pytest.raises(ValueError, match="read-only"):
        solution.q[0, 0] = 1.0
    with pytest.raises(AttributeError):
        solution.pitch = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "argument", "error"),
    [
        ({"target": [1.0, 2.0]}, "target", ck.ShapeError),
        ({"target": "abc"}, "target", ck.InvalidArgumentError),
        ({"target": [[1.0, 2.0, 3.0], [1.0]]}, "target", ck.InvalidArgumentError),
        ({"target": [1 + 1j, 0, 0]}, "target", ck.InvalidArgumentError),
        ({"target": PAPER_TARGET, "pitch": math.nan}, "pitch", ck.NonFiniteError),
        ({"target": PAPER_TARGET, "pitch": "up"}, "pitch", ck.InvalidArgumentError),
        ({"target": PAPER_TARGET, "q_near": [0.0, 0.0]}, "q_near", ck.ShapeError),
        (
            {"target": np.zeros((2, 3)), "q_near": np.zeros((3, 4))},
            "q_near",
            ck.InvalidArgumentError,
        ),
    ],
)
def test_bad_input(
    arm: ck.CucumberArm, kwargs: dict[str, object], argument: str, error: type
) -> None:
    with pytest.raises(error) as info:
        arm.ik(**kwargs)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)
