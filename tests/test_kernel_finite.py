"""The batch kernels' finiteness proof: every family reports its first non-finite row.

Each batch kernel of the FK and Jacobian fronts (the cucumber arm's closed form, the D-H
product, the chain of a URDF arm, Pinocchio's algorithms for a model the chain does not
cover) checks the rows it reads and returns the first row holding a NaN or an
infinity, or -1; the Python front (cukekin.model._rows.over_rows) raises from that report
the NonFiniteError that ``check_finite`` raises for the whole array, with no pass of its
own over ``q``. Rows that are finite, however huge, are never reported.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin import _core
from cukekin._validate import check_finite
from tests.reference import random_table
from tests.robots import mimic_urdf, robot_arm

BAD = [math.nan, math.inf, -math.inf]
# Finite values a careless test (an exponent check off by one, a sum) would call non-finite.
EDGES = [
    np.finfo(np.float64).max,
    -np.finfo(np.float64).max,
    5e-324,
    -0.0,
    1e300,
    -1e308,
    2.0**20 + 0.5,
]


def _branched() -> ck.Arm:
    """Two branches from the base: the tool's chain reads q[0] and q[2], never q[1]."""
    joint = (
        '<joint name="{}" type="revolute"><parent link="{}"/><child link="{}"/>'
        '<origin xyz="0.2 0 0.1"/><axis xyz="0 0 1"/>'
        '<limit lower="-2" upper="2" velocity="1" effort="1"/></joint>'
    )
    urdf = (
        '<robot name="b"><link name="base"/><link name="a"/><link name="side"/><link name="c"/>'
        + joint.format("j0", "base", "a")
        + joint.format("j1", "base", "side")
        + joint.format("j2", "a", "c")
        + "</robot>"
    )
    return ck.Arm.from_urdf(urdf, tool_frame="c")


def _arms() -> dict[str, ck.Arm]:
    rng = np.random.default_rng(3)
    return {
        "cucumber": ck.CucumberArm(),
        "cucumber-dh": ck.Arm(ck.CucumberArm().dh),
        "dh6": ck.Arm(random_table(rng, 6, "standard")),
        "mdh3": ck.Arm(random_table(rng, 3, "modified")),
        "ur5-chain": robot_arm("ur5"),
        "branched-chain": _branched(),
        "mimic-pinocchio": ck.Arm.from_urdf(mimic_urdf()),
    }


ARMS = _arms()


def _calls(arm: ck.Arm) -> dict[str, Callable[[object], object]]:
    calls: dict[str, Callable[[object], object]] = {"fk": arm.fk, "jacobian": arm.jacobian}
    if isinstance(arm, ck.CucumberArm):
        calls["tool_position"] = arm.tool_position
    return calls


def test_the_arms_take_the_families_they_are_named_for() -> None:
    assert isinstance(ARMS["cucumber"], ck.CucumberArm)
    for name in ("ur5-chain", "branched-chain"):
        arm = ARMS[name]
        assert arm._core.has_chain(arm.tool_frame_id), name
    mimic = ARMS["mimic-pinocchio"]
    assert not mimic._core.has_chain(mimic.tool_frame_id)


def _expected(q: np.ndarray) -> str:
    with pytest.raises(ck.NonFiniteError) as error:
        check_finite(q, "q")
    return str(error.value)


# 40_000 rows: split over the threads in every family (8192-row chunks at least).
@pytest.mark.parametrize("name", list(ARMS))
@pytest.mark.parametrize("rows", [1, 37, 40_000])
@pytest.mark.parametrize("value", BAD, ids=["nan", "inf", "-inf"])
def test_a_non_finite_entry_raises_check_finites_error(name: str, rows: int, value: float) -> None:
    arm = ARMS[name]
    rng = np.random.default_rng(rows)
    q = rng.uniform(-1.0, 1.0, (rows, arm.n))
    for row in sorted({rows - 1, rows // 2, rows // 3})[::-1]:  # several: the first is named
        q[row, rng.integers(arm.n)] = value
    for call_name, call in _calls(arm).items():
        with pytest.raises(ck.NonFiniteError) as error:
            call(q)
        assert str(error.value) == _expected(q), (name, call_name)


@pytest.mark.parametrize("name", list(ARMS))
def test_the_error_names_the_entry_of_a_batch_of_any_shape(name: str) -> None:
    arm = ARMS[name]
    q = np.zeros((3, 2, arm.n))
    q[2, 1, arm.n - 1] = math.nan
    q[2, 1, 0] = math.inf  # the first of the row is named, as check_finite does
    for call in _calls(arm).values():
        with pytest.raises(ck.NonFiniteError, match=r"^q: .*got inf at index \(2, 1, 0\)$"):
            call(q)
        with pytest.raises(ck.NonFiniteError, match=r"^q: "):
            call(q[2, 1])  # one configuration: the single path declines, the batch refuses
        with pytest.raises(ck.NonFiniteError, match=r"^q: "):
            call(q[:, :, ::-1])  # not contiguous: copied, then checked


def test_an_entry_off_the_tools_chain_is_checked_too() -> None:
    arm = ARMS["branched-chain"]
    q = np.zeros((5, 3))
    q[4, 1] = math.nan  # j1: on another branch, never read by the chain's walk
    for call in (arm.fk, arm.jacobian):
        with pytest.raises(ck.NonFiniteError, match=r"index \(4, 1\)"):
            call(q)
    q[4, 1] = 0.0
    assert np.isfinite(arm.fk(q)).all()


@pytest.mark.parametrize("name", list(ARMS))
def test_finite_extremes_are_never_reported(name: str) -> None:
    arm = ARMS[name]
    q = np.array(
        [[EDGES[(i + j) % len(EDGES)] for j in range(arm.n)] for i in range(3 * len(EDGES))]
    )
    for call in _calls(arm).values():
        out = np.asarray(call(q))
        assert out.shape[0] == q.shape[0]


def _kernels() -> dict[str, tuple[Callable[[np.ndarray, np.ndarray], int], int, tuple[int, ...]]]:
    """Each compiled batch entry: (kernel(q, out), joints, one output's shape)."""
    cucumber = _core.kin.CucumberKernel(*ck.CucumberArm().lengths)
    dh = ck.model._kinematics.dh_kernel(ARMS["dh6"].dh)
    ur5 = ARMS["ur5-chain"]
    mimic = ARMS["mimic-pinocchio"]
    return {
        "cucumber.fk": (cucumber.fk, 4, (4, 4)),
        "cucumber.position": (cucumber.position, 4, (3,)),
        "cucumber.jacobian": (cucumber.jacobian, 4, (6, 4)),
        "dh.fk": (dh.fk, 6, (4, 4)),
        "dh.jacobian": (dh.jacobian, 6, (6, 6)),
        "chain.fk": (lambda q, o: ur5._core.fk(ur5.tool_frame_id, q, o), 6, (4, 4)),
        "chain.jacobian": (lambda q, o: ur5._core.jacobian(ur5.tool_frame_id, q, o), 6, (6, 6)),
        "pinocchio.fk": (lambda q, o: mimic._core.fk(mimic.tool_frame_id, q, o), 3, (4, 4)),
        "pinocchio.jacobian": (
            lambda q, o: mimic._core.jacobian(mimic.tool_frame_id, q, o),
            3,
            (6, mimic.nv),
        ),
    }


KERNELS = _kernels()


@pytest.mark.parametrize("kernel", list(KERNELS))
def test_a_kernel_reports_minus_one_for_finite_rows_and_none(kernel: str) -> None:
    run, n, shape = KERNELS[kernel]
    assert run(np.zeros((0, n)), np.empty((0, *shape))) == -1
    q = np.random.default_rng(1).uniform(-4.0, 4.0, (300, n))
    assert run(q, np.empty((300, *shape))) == -1


@settings(max_examples=60, deadline=None)
@given(
    kernel=st.sampled_from(list(KERNELS)),
    # Block edges of every family (8, 32, 64 rows), the prefetch's (three blocks left:
    # common/blocks.hpp's prefetch_ahead) and past a thread's first chunk.
    rows=st.sampled_from(
        [1, 7, 8, 9, 23, 24, 25, 31, 32, 33, 63, 64, 65, 95, 96, 97, 191, 192, 193, 200, 20_000]
    ),
    data=st.data(),
)
def test_a_kernel_reports_its_first_non_finite_row(
    kernel: str, rows: int, data: st.DataObject
) -> None:
    run, n, shape = KERNELS[kernel]
    q = np.random.default_rng(rows).uniform(-2.0, 2.0, (rows, n))
    bad = data.draw(st.sets(st.integers(0, rows - 1), min_size=1, max_size=3))
    for row in bad:
        q[row, data.draw(st.integers(0, n - 1))] = data.draw(st.sampled_from(BAD))
    assert run(q, np.empty((rows, *shape))) == min(bad)
