"""FK and Jacobians: Pinocchio, the batch path, yourdfpy and a plain D-H product agree."""

from __future__ import annotations

import io

import numpy as np
import pytest
import yourdfpy
from hypothesis import given
from hypothesis import strategies as st

import cukekin as ck
from tests.conftest import limited_q
from tests.reference import dh_product, random_table, to_modified
from tests.reference_kinematics import pinocchio_fk, pinocchio_jacobian
from tests.robots import robot_arm

ANY_Q = st.lists(st.floats(-3.2, 3.2), min_size=4, max_size=4).map(np.array)


@given(ANY_Q)
def test_fk_pinocchio_matches_dh_product_off_the_constraint(q: np.ndarray) -> None:
    arm = ck.CucumberArm()
    np.testing.assert_allclose(pinocchio_fk(arm, q), dh_product(arm.dh, q), atol=1e-12)
    np.testing.assert_allclose(arm.fk(q), dh_product(arm.dh, q), atol=1e-12)


# yourdfpy (through trimesh's scene graph) treats a joint value within 1e-8 of
# the last one as unchanged (np.allclose's default atol): found by this test.
# Such values are left out of its strategy.
YOURDFPY_Q = st.lists(
    st.floats(-3.2, 3.2).filter(lambda v: v == 0.0 or abs(v) > 1e-7), min_size=4, max_size=4
).map(np.array)


@given(YOURDFPY_Q)
def test_fk_yourdfpy_matches_pinocchio(q: np.ndarray) -> None:
    arm = ck.CucumberArm()
    robot = yourdfpy.URDF.load(
        io.StringIO(arm.urdf), load_meshes=False, build_collision_scene_graph=False
    )
    robot.update_cfg(q)
    np.testing.assert_allclose(robot.get_transform("tool", "base_link"), arm.fk(q), atol=1e-12)


def test_as_yourdfpy_is_posed_like_fk(arm: ck.CucumberArm) -> None:
    q = np.radians([15.95, 55.82, -33.48, -22.34])
    robot = arm.as_yourdfpy(q)
    np.testing.assert_allclose(robot.get_transform("tool", "base_link"), arm.fk(q), atol=1e-12)
    assert robot.num_actuated_joints == 4 and "tool" in robot.link_map
    with pytest.raises(ck.InvalidArgumentError, match=r"^q"):
        arm.as_yourdfpy(np.zeros((2, 4)))


@pytest.mark.parametrize("batch", [(1,), (7,), (3, 5), (9000,)])
def test_batch_fk_and_jacobian_equal_pinocchio(arm: ck.CucumberArm, batch: tuple[int, ...]) -> None:
    rng = np.random.default_rng(1)
    q = rng.uniform(-3.2, 3.2, (*batch, 4))
    fk = arm.fk(q)
    jac = arm.jacobian(q)
    assert fk.shape == (*batch, 4, 4) and jac.shape == (*batch, 6, 4)
    flat_q = q.reshape(-1, 4)
    picks = flat_q[:: max(1, flat_q.shape[0] // 50)]
    rows = np.arange(0, flat_q.shape[0], max(1, flat_q.shape[0] // 50))
    np.testing.assert_allclose(fk.reshape(-1, 4, 4)[rows], pinocchio_fk(arm, picks), atol=1e-13)
    jac_pin = pinocchio_jacobian(arm, picks)
    np.testing.assert_allclose(jac.reshape(-1, 6, 4)[rows], jac_pin, atol=1e-13)


@given(st.integers(1, 7), st.sampled_from(["standard", "modified"]), st.integers(0, 2**32 - 1))
def test_batch_matches_pinocchio_for_any_table(n: int, convention: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    arm = ck.Arm(random_table(rng, n, convention))
    q = rng.uniform(-3, 3, (5, n))
    np.testing.assert_allclose(arm.fk(q), pinocchio_fk(arm, q), atol=1e-12)
    np.testing.assert_allclose(arm.jacobian(q), pinocchio_jacobian(arm, q), atol=1e-12)


def _vee(m: np.ndarray) -> np.ndarray:
    vee: np.ndarray = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]]) / 2.0
    return vee


@given(st.integers(1, 7), st.integers(0, 2**32 - 1))
def test_jacobian_matches_central_differences(n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    arm = ck.Arm(random_table(rng, n, str(rng.choice(["standard", "modified"]))))
    q = rng.uniform(-3, 3, n)
    h = 1e-6
    jac = arm.jacobian(q)
    rotation = arm.fk(q)[:3, :3]
    for i in range(n):
        step = np.zeros(n)
        step[i] = h
        plus, minus = arm.fk(q + step), arm.fk(q - step)
        np.testing.assert_allclose(jac[:3, i], (plus[:3, 3] - minus[:3, 3]) / (2 * h), atol=1e-8)
        d_rotation = (plus[:3, :3] - minus[:3, :3]) / (2 * h)
        np.testing.assert_allclose(jac[3:, i], _vee(d_rotation @ rotation.T), atol=1e-8)
    np.testing.assert_allclose(arm.jacobian(q[None])[0], jac, atol=1e-12)


@given(st.integers(1, 7), st.integers(0, 2**32 - 1))
def test_standard_and_modified_give_the_same_fk(n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    standard = random_table(rng, n, "standard")
    modified = to_modified(standard)
    q = rng.uniform(-3, 3, (4, n))
    np.testing.assert_allclose(ck.Arm(standard).fk(q), ck.Arm(modified).fk(q), atol=1e-12)
    np.testing.assert_allclose(
        ck.Arm(standard).jacobian(q), ck.Arm(modified).jacobian(q), atol=1e-12
    )


@given(limited_q())
def test_tool_position_matches_the_papers_formula(q: np.ndarray) -> None:
    arm = ck.CucumberArm()
    l1, l2, l3, l4 = arm.lengths
    q = q.copy()
    q[3] = -(q[1] + q[2])
    r = l2 * np.cos(q[1]) + l3 * np.cos(q[1] + q[2]) + l4
    expected = [
        r * np.cos(q[0]),
        r * np.sin(q[0]),
        l1 + l2 * np.sin(q[1]) + l3 * np.sin(q[1] + q[2]),
    ]
    np.testing.assert_allclose(arm.tool_position(q), expected, atol=1e-15)


def test_fk_outputs_are_fresh_arrays(arm: ck.CucumberArm) -> None:
    q = np.zeros(4)
    first = arm.fk(q)
    first[0, 0] = 99.0
    assert arm.fk(q)[0, 0] != 99.0


@pytest.mark.parametrize(
    ("q", "error"),
    [
        (np.zeros(3), ck.ShapeError),
        (np.zeros((2, 5)), ck.ShapeError),
        (5.0, ck.ShapeError),
        ([[0.0, 0.0, 0.0, 0.0], [0.0, 0.0]], ck.InvalidArgumentError),
        (["a", "b", "c", "d"], ck.InvalidArgumentError),
        ("0000", ck.InvalidArgumentError),
        (np.array([0, 0, np.nan, 0]), ck.NonFiniteError),
        (np.array([[0, 0, 0, np.inf]]), ck.NonFiniteError),
        (np.zeros(4, dtype=complex), ck.InvalidArgumentError),
        (None, ck.InvalidArgumentError),
    ],
)
def test_bad_q_raises_our_error_naming_q(arm: ck.CucumberArm, q: object, error: type) -> None:
    for method in (arm.fk, arm.jacobian, arm.within_limits):
        with pytest.raises(error) as info:
            method(q)
        assert str(info.value).startswith("q:")


def test_arm_rejects_non_table() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="table"):
        ck.Arm([1, 2, 3])  # type: ignore[arg-type]


def test_within_limits(arm: ck.CucumberArm) -> None:
    inside = np.radians([0, 45, -45, 0])
    outside = np.radians([0, -1, -45, 0])
    np.testing.assert_array_equal(arm.within_limits([inside, outside]), [True, False])
    assert bool(arm.within_limits(arm.dh.upper))


def test_integer_and_float32_input(arm: ck.CucumberArm) -> None:
    np.testing.assert_allclose(arm.fk([0, 1, 0, 0]), arm.fk([0.0, 1.0, 0.0, 0.0]))
    q32 = np.array([0.1, 0.2, -0.3, 0.1], dtype=np.float32)
    np.testing.assert_allclose(arm.fk(q32), arm.fk(q32.astype(np.float64)))


def test_closed_form_equals_the_general_dh_product(arm: ck.CucumberArm) -> None:
    rng = np.random.default_rng(5)
    q = rng.uniform(-3.2, 3.2, (3000, 4))
    general = ck.Arm(arm.dh)  # same table, no specialisation
    np.testing.assert_allclose(arm.fk(q), general.fk(q), atol=1e-14)
    np.testing.assert_allclose(arm.jacobian(q), general.jacobian(q), atol=1e-14)


def test_urdf_arm_limits_cannot_be_unlocked() -> None:
    arm = robot_arm("ur5")
    for name in ("lower", "upper", "velocity_limit", "acceleration_limit"):
        with pytest.raises(ValueError, match="WRITEABLE"):
            getattr(arm, name).setflags(write=True)


def test_check_q_hands_back_a_writable_array_of_its_own() -> None:
    arm = robot_arm("ur5")
    given = np.zeros(arm.n)
    for checked in (arm.check_q(given), arm.require_within_limits(given)):
        assert checked.flags.writeable and not np.shares_memory(checked, given)
