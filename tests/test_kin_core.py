"""The compiled FK/Jacobian kernels (cukekin._core.kin) against the numpy oracle and Pinocchio.

Contract: sines and cosines within 2 ulp of 1 of libm's for |q| <= 2^20 rad and
libm's own beyond; FK and Jacobians within a few ulp of the tool's reach of the
numpy implementation they replaced (tests/reference_kinematics.py) and of
Pinocchio at any finite angle; batch == single bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cukekin as ck
from cukekin import _core
from tests import reference_kinematics as ref
from tests.reference import random_table

EPS = float(np.finfo(np.float64).eps)
BATCHES = [(), (1,), (3, 5)]
FINITE = st.floats(allow_nan=False, allow_infinity=False)


def _one_joint() -> ck.Arm:
    """A = Rz(q) Tx(1): its transform's first column is (cos q, sin q, 0)."""
    return ck.Arm(ck.DHTable((ck.DHLink(a=1.0, alpha=0.0, d=0.0, name="j"),)))


def _reach(arm: ck.Arm) -> float:
    """An upper bound of the tool's distance from the base [m] (the error scale)."""
    table = arm.dh
    links = sum(abs(link.a) + abs(link.d) for link in table.links)
    return (
        1.0
        + links
        + float(np.abs(table.transform_dh0_to_base[:3, 3]).sum())
        + float(np.abs(table.transform_tool_to_dhn[:3, 3]).sum())
    )


@given(hnp.arrays(np.float64, 64, elements=st.floats(-(2.0**20), 2.0**20)))
def test_sincos_within_two_ulp_of_libm_on_the_vector_path(x: np.ndarray) -> None:
    t = _one_joint().fk(x[:, None])
    cos = np.array([math.cos(v) for v in x])
    sin = np.array([math.sin(v) for v in x])
    assert np.abs(t[:, 0, 0] - cos).max() <= 2 * EPS / 2
    assert np.abs(t[:, 1, 0] - sin).max() <= 2 * EPS / 2


@given(hnp.arrays(np.float64, 16, elements=FINITE.filter(lambda v: abs(v) > 2.0**20)))
def test_sincos_is_libms_beyond_the_bound(x: np.ndarray) -> None:
    t = _one_joint().fk(x[:, None])
    np.testing.assert_array_equal(t[:, 0, 0], [math.cos(v) for v in x])
    np.testing.assert_array_equal(t[:, 1, 0], [math.sin(v) for v in x])
    assert _core.kin.SINCOS_VECTOR_BOUND == 2.0**20


def test_sincos_exact_points() -> None:
    t = _one_joint().fk(np.array([[0.0], [-0.0], [1e-300], [5e-324]]))
    np.testing.assert_array_equal(t[:, 0, 0], 1.0)
    np.testing.assert_array_equal(t[:, 1, 0], [0.0, -0.0, 1e-300, 5e-324])


def _moderate(n: int) -> st.SearchStrategy[np.ndarray]:
    return hnp.arrays(np.float64, (7, n), elements=st.floats(-1e5, 1e5))


def _oracle_atol(q: np.ndarray, reach: float) -> float:
    # The oracle forms q2 + q3 (and q + theta), rounded to an ulp of the larger angle.
    return reach * (16 * EPS + 4 * float(np.spacing(np.abs(q).max() + 1.0)))


@given(_moderate(4))
def test_cucumber_kernel_equals_the_numpy_oracle(q: np.ndarray) -> None:
    arm = ck.CucumberArm()
    atol = _oracle_atol(q, _reach(arm))
    np.testing.assert_allclose(arm.fk(q), ref.cucumber_fk(arm.lengths, q), rtol=0, atol=atol)
    jac = ref.cucumber_jacobian(arm.lengths, q)
    np.testing.assert_allclose(arm.jacobian(q), jac, rtol=0, atol=atol)
    np.testing.assert_allclose(arm.tool_position(q), arm.fk(q)[..., :3, 3], rtol=0, atol=0)


@given(st.integers(1, 7), st.sampled_from(["standard", "modified"]), st.integers(0, 2**32 - 1))
def test_dh_kernel_equals_the_numpy_oracle(n: int, convention: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    arm = ck.Arm(random_table(rng, n, convention))
    q = rng.uniform(-4, 4, (9, n)) * rng.choice([1.0, 1e3], (9, 1))
    atol = _oracle_atol(q, _reach(arm))
    np.testing.assert_allclose(arm.fk(q), ref.batch_fk(arm.dh, q), rtol=0, atol=atol)
    np.testing.assert_allclose(arm.jacobian(q), ref.batch_jacobian(arm.dh, q), rtol=0, atol=atol)


HUGE = st.one_of(st.floats(-1e6, 1e6), st.floats(1e5, 1e300), st.floats(-1e300, -1e5))


@given(hnp.arrays(np.float64, (3, 4), elements=HUGE))
def test_cucumber_kernel_equals_pinocchio_at_any_angle(q: np.ndarray) -> None:
    arm = ck.CucumberArm()
    atol = 16 * EPS * _reach(arm)
    np.testing.assert_allclose(arm.fk(q), ref.pinocchio_fk(arm, q), rtol=0, atol=atol)
    np.testing.assert_allclose(arm.jacobian(q), ref.pinocchio_jacobian(arm, q), rtol=0, atol=atol)


@given(st.integers(1, 7), st.sampled_from(["standard", "modified"]), st.integers(0, 2**32 - 1))
def test_dh_kernel_equals_pinocchio_at_huge_angles(n: int, convention: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    arm = ck.Arm(random_table(rng, n, convention))
    q = rng.uniform(-1, 1, (4, n)) * 10.0 ** rng.integers(0, 300, (4, n))
    atol = 64 * EPS * _reach(arm)
    np.testing.assert_allclose(arm.fk(q), ref.pinocchio_fk(arm, q), rtol=0, atol=atol)
    np.testing.assert_allclose(arm.jacobian(q), ref.pinocchio_jacobian(arm, q), rtol=0, atol=atol)


def test_the_issue_drift_case_1e15_rad() -> None:
    # numpy's batch FK drifted 1.6 cm from Pinocchio at 1e15 rad (issue 10).
    arm = ck.Arm(random_table(np.random.default_rng(3), 6, "standard"))
    q = np.full((2, 6), 1e15) * [[1.0], [-1.0]]
    err = np.abs(arm.fk(q) - ref.pinocchio_fk(arm, q))[..., :3, 3].max()
    assert err <= 1e-14


def _arms() -> list[ck.Arm]:
    rng = np.random.default_rng(11)
    return [
        ck.CucumberArm(),
        ck.Arm(ck.CucumberArm().dh),
        ck.Arm(random_table(rng, 6, "standard")),
        ck.Arm(random_table(rng, 3, "modified")),
    ]


@pytest.mark.parametrize("arm", _arms(), ids=["cucumber", "cucumber-dh", "dh6", "mdh3"])
@pytest.mark.parametrize("batch", BATCHES, ids=str)
def test_batch_equals_single_bit_for_bit(arm: ck.Arm, batch: tuple[int, ...]) -> None:
    rng = np.random.default_rng(len(batch))
    q = rng.uniform(-3, 3, (*batch, arm.n)) * rng.choice([1.0, 1e7], (*batch, 1))
    fk, jac = arm.fk(q), arm.jacobian(q)
    assert fk.shape == (*batch, 4, 4) and jac.shape == (*batch, 6, arm.n)
    flat_fk, flat_jac = fk.reshape(-1, 4, 4), jac.reshape(-1, 6, arm.n)
    for i, row in enumerate(q.reshape(-1, arm.n)):
        np.testing.assert_array_equal(arm.fk(row), flat_fk[i])  # the fast path
        np.testing.assert_array_equal(arm.fk(row.tolist()), flat_fk[i])  # a list of floats
        np.testing.assert_array_equal(arm.fk(row[None])[0], flat_fk[i])  # the batch path
        np.testing.assert_array_equal(arm.jacobian(row), flat_jac[i])
        np.testing.assert_array_equal(arm.jacobian(row[None])[0], flat_jac[i])
        if isinstance(arm, ck.CucumberArm):
            np.testing.assert_array_equal(arm.tool_position(row), flat_fk[i, :3, 3])


def test_a_large_batch_split_over_threads_equals_its_rows() -> None:
    arm = ck.CucumberArm()
    q = np.random.default_rng(2).uniform(-3, 3, (50_001, 4))
    fk, jac, pos = arm.fk(q), arm.jacobian(q), arm.tool_position(q)
    for i in (0, 8191, 8192, 25_000, 50_000):
        np.testing.assert_array_equal(fk[i], arm.fk(q[i]))
        np.testing.assert_array_equal(jac[i], arm.jacobian(q[i]))
        np.testing.assert_array_equal(pos[i], arm.tool_position(q[i]))


def test_nan_rows_stay_in_their_row() -> None:
    arm = ck.CucumberArm()
    q = np.random.default_rng(4).uniform(-3, 3, (100, 4))
    bad = q.copy()
    bad[[3, 64], 1] = np.nan
    for kernel, shape in (("fk", (4, 4)), ("jacobian", (6, 4)), ("position", (3,))):
        clean, dirty = np.empty((100, *shape)), np.empty((100, *shape))
        getattr(arm._kin, kernel)(q, clean)
        getattr(arm._kin, kernel)(bad, dirty)
        keep = np.ones(100, dtype=bool)
        keep[[3, 64]] = False
        np.testing.assert_array_equal(dirty[keep], clean[keep])
        assert np.isnan(dirty[3]).any() and np.isnan(dirty[64]).any()
        assert getattr(arm._kin, kernel + "1")(bad[3]) is None  # the single path declines


@pytest.mark.parametrize("arm", _arms()[:3], ids=["cucumber", "cucumber-dh", "dh6"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_q_is_refused_on_every_path(arm: ck.Arm, value: float) -> None:
    for q in (np.full(arm.n, value), [value] * arm.n, np.full((2, arm.n), value)):
        for call in (arm.fk, arm.jacobian):
            with pytest.raises(ck.NonFiniteError, match=r"^q"):
                call(q)


def test_the_fast_path_declines_what_it_cannot_read() -> None:
    arm = ck.CucumberArm()
    q = np.array([0.1, 0.5, -0.4, 0.2])
    expected = arm.fk(q)
    big_endian = q.astype(">f8")
    strided = np.repeat(q, 2)[::2]
    readonly = q.copy()
    readonly.setflags(write=False)
    for other in (big_endian, strided, readonly):
        np.testing.assert_array_equal(arm.fk(other), expected)
    assert arm._kin.fk1(big_endian) is None and arm._kin.fk1(strided) is None
    assert arm._kin.fk1(q.astype(np.float32)) is None and arm._kin.fk1([0.1, 0.5, -0.4, 1]) is None
    assert arm._kin.fk1(np.zeros(5)) is None and arm._kin.fk1(None) is None
    np.testing.assert_array_equal(arm.fk(tuple(q.tolist())), expected)


def test_outputs_are_fresh_and_inputs_unchanged() -> None:
    arm = ck.CucumberArm()
    q = np.random.default_rng(6).uniform(-1, 1, (5, 4))
    before = q.copy()
    first, second = arm.fk(q), arm.fk(q)
    assert not np.shares_memory(first, second) and not np.shares_memory(first, q)
    single = arm.fk(q[0])
    single[0, 0] = 7.0
    assert arm.fk(q[0])[0, 0] != 7.0
    np.testing.assert_array_equal(q, before)


def test_empty_batches() -> None:
    arm = ck.CucumberArm()
    assert arm.fk(np.zeros((0, 4))).shape == (0, 4, 4)
    assert arm.jacobian(np.zeros((2, 0, 4))).shape == (2, 0, 6, 4)
    assert ck.Arm(arm.dh).fk(np.zeros((0, 4))).shape == (0, 4, 4)


def test_the_one_array_reader_never_writes_a_converted_copy() -> None:
    """bindings/ndarray.hpp: an output of another dtype is refused (its writes would be lost)."""
    from cukekin import _core

    solver = _core.ik.Solver(0.1, 0.3, 0.3, 0.1, [-3.0] * 4, [3.0] * 4)
    target = np.array([[0.4, 0.1, 0.3]])
    q32 = np.zeros((1, 4), np.float32)
    with pytest.raises(TypeError):  # nanobind's caster used to convert it: q32 stayed zero
        solver.solve(target, np.zeros(1), None, q32, np.empty(1, np.int8), None)  # type: ignore[arg-type]
    assert not q32.any()
    q = np.zeros((1, 4))
    solver.solve(target.astype(np.float32), np.zeros(1), None, q, np.empty(1, np.int8), None)
    assert np.isfinite(q).all() and q.any()  # an input of another dtype is converted
