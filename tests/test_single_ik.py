"""One target per call: one kernel call, the same IKSolution as the batch row."""

from __future__ import annotations

import gc
import math
import pickle
import sys
import tracemalloc
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cukekin as ck
from cukekin import _core
from cukekin.model._ik_solution import CucumberIKSolution, IKSolution

TARGETS = [
    [0.7, 0.2, 0.67],  # the paper's, OK
    [0.0, 0.0, 0.9],  # the base axis: SINGULAR
    [2.0, 0.0, 0.3],  # OUT_OF_REACH
    [0.6, 0.1, 0.4],  # JOINT_LIMIT
    [math.nan, 0.0, 0.5],  # NON_FINITE
    [math.inf, 0.0, 0.5],
]


def _plain_forms(point: list[float]) -> list[Any]:
    """The forms the kernel reads itself: list, tuple, float64 (3,) of any stride."""
    strided = np.zeros(6)
    strided[::2] = point
    read_only = np.array(point)
    read_only.setflags(write=False)
    return [list(point), tuple(point), np.array(point), strided[::2], read_only]


def _other_forms(point: list[float]) -> list[Any]:
    """Forms that take the validating path: other dtypes, byte orders, element types."""
    return [
        np.array(point, dtype=">f8"),
        [np.float64(v) for v in point],
        np.array([point]).T[:, 0].copy(order="F"),
    ]


def _same(one: ck.IKSolution, row: ck.IKSolution) -> None:
    """Every public attribute of a single solution equals the batch row's."""
    assert type(one) is CucumberIKSolution
    assert one.q.shape == (4,) and one.target.shape == (3,) and one.status.shape == ()
    np.testing.assert_array_equal(one.q, row.q[0])  # bit for bit, NaN rows included
    np.testing.assert_array_equal(one.target, row.target[0])
    assert int(one.status) == int(row.status[0])
    assert bool(one.ok) == bool(row.ok[0]) and one.all_ok == row.all_ok
    assert one.status_names == row.status_names[0]
    assert one.pitch == row.pitch
    np.testing.assert_array_equal(one.residual, row.residual[0])
    assert not one.q.flags.writeable and not one.target.flags.writeable


@pytest.mark.parametrize("point", TARGETS)
def test_plain_forms_equal_the_batch_row(arm: ck.CucumberArm, point: list[float]) -> None:
    row = arm.ik(np.array([point]))
    for form in _plain_forms(point):
        _same(arm.ik(form), row)
        _same(arm.ik(form, pitch=0.0), row)


@pytest.mark.parametrize("point", TARGETS[:4])
def test_other_forms_take_the_checked_path(arm: ck.CucumberArm, point: list[float]) -> None:
    row = arm.ik(np.array([point]))
    for form in _other_forms(point):
        _same(arm.ik(form), row)


@given(
    st.lists(st.floats(-1.5, 1.5), min_size=3, max_size=3),
    st.floats(-1.0, 1.0),
)
def test_kernel_built_equals_python_built(point: list[float], pitch: float) -> None:
    arm = ck.CucumberArm()
    one = arm.ik(point, pitch=pitch)
    row = arm.ik(np.array([point]), pitch=pitch)
    _same(one, row)
    # The same object the constructor makes from the kernel's numbers.
    built = CucumberIKSolution(tuple(point), tuple(one.q.tolist()), int(one.status), pitch)
    assert repr(built) == repr(one)


def test_pitch_that_is_not_a_plain_float(arm: ck.CucumberArm) -> None:
    point = [0.7, 0.2, 0.67]
    reference = arm.ik(np.array([point]), pitch=0.1)
    for pitch in (np.float64(0.1), np.array(0.1), 0.1):
        solution = arm.ik(point, pitch=pitch)
        np.testing.assert_array_equal(np.reshape(solution.q, (-1, 4))[0], reference.q[0])
    with pytest.raises(ck.InvalidArgumentError, match="pitch"):
        arm.ik(point, pitch=math.nan)
    with pytest.raises(ck.InvalidArgumentError, match="pitch"):
        arm.ik(point, pitch=math.inf)


def test_strict_and_q_near_still_checked(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.UnreachableTarget):
        arm.ik([2.0, 0.0, 0.3], strict=True)
    assert arm.ik([0.7, 0.2, 0.67], strict=True).ok
    near = arm.ik([0.7, 0.2, 0.67], q_near=[0.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(near.q, arm.ik([0.7, 0.2, 0.67]).q)


def test_no_reference_is_leaked(arm: ck.CucumberArm) -> None:
    point = [0.7, 0.2, 0.67]
    fk = arm._ik._fk_position
    pitch = 0.25
    arm.ik(point, pitch=pitch)
    gc.collect()
    before = (sys.getrefcount(fk), sys.getrefcount(pitch), sys.getrefcount(IKSolution))
    tracemalloc.start()
    for _ in range(4_000):  # a leaked solution or tuple per call: 400 kB and more
        arm.ik(point, pitch=pitch).residual  # noqa: B018 (built, used, dropped)
    gc.collect()
    current, _ = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    after = (sys.getrefcount(fk), sys.getrefcount(pitch), sys.getrefcount(IKSolution))
    assert after == before
    assert current < 60_000  # bytes: nothing per call survives it


def test_a_solution_is_collectable_and_keeps_its_referents(arm: ck.CucumberArm) -> None:
    solution = arm.ik([0.7, 0.2, 0.67])
    referents = gc.get_referents(solution)
    assert any(type(r) is tuple and len(r) == 4 for r in referents)
    assert gc.is_tracked(solution)


def test_the_kernel_returns_plain_numbers_of_the_batch_row(arm: ck.CucumberArm) -> None:
    """Issue 24 seam 7: the kernel made IKSolution objects; now it returns numbers."""
    assert not hasattr(_core.ik, "set_solution_type")
    core = arm._ik._core
    for point in TARGETS:
        solved = core.solve_point(list(point), 0.0)
        assert solved is not None
        code, target, q = solved
        assert type(code) is int and type(target) is tuple and type(q) is tuple
        assert all(type(v) is float for v in (*target, *q))
        row_q, row_status = np.empty((1, 4)), np.empty(1, np.int8)
        core.solve(np.array([point]), np.zeros(1), None, row_q, row_status, None)
        assert code == row_status[0] and np.array_equal(q, row_q[0], equal_nan=True)
        assert np.array_equal(target, point, equal_nan=True)
    assert core.solve_point([0.7, 0.2], 0.0) is None and core.solve_point(TARGETS[0], 1) is None


def test_every_construction_goes_through_the_one_constructor(
    arm: ck.CucumberArm, monkeypatch: pytest.MonkeyPatch
) -> None:
    from cukekin.model import _ik_solution as _solution

    seen: list[int] = []
    fill = _solution._fill

    def counting(solution: IKSolution, code: int, *rest: Any) -> IKSolution:
        seen.append(code)
        return fill(solution, code, *rest)

    monkeypatch.setattr(_solution, "_fill", counting)
    one = arm.ik([0.7, 0.2, 0.67])  # the kernel's single-target path
    batch = arm.ik(np.array(TARGETS))  # the batch path
    copied = pickle.loads(pickle.dumps(one))
    row = batch[2]
    CucumberIKSolution((0.1, 0.2, 0.3), (0.0, 0.0, 0.0, 0.0), 0, 0.0)
    assert seen == [0, -1, 0, -1, 0]  # one target, a batch, its pickle (one), a row, the class
    assert type(one) is type(copied) is type(row) is CucumberIKSolution
    assert np.array_equal(copied.q, one.q) and copied.status == one.status


@pytest.mark.parametrize("form", ["array", "list", "float32", "empty"])
def test_batch_solution_of_the_kernel_equals_the_checked_constructor(
    arm: ck.CucumberArm, form: str
) -> None:
    rows = np.array(TARGETS * 3)[: 0 if form == "empty" else None]
    given: Any = {"array": rows, "list": rows.tolist(), "float32": rows.astype(np.float32)}.get(
        form, rows
    )
    kernel = arm.ik(given)
    checked = IKSolution(kernel.target, kernel.q, kernel.status, kernel.pitch)
    for name in ("target", "q", "status", "ok", "status_names"):
        np.testing.assert_array_equal(getattr(kernel, name), getattr(checked, name))
    for values in (kernel.target, kernel.q, kernel.status):
        assert not values.flags.writeable
        with pytest.raises(ValueError, match="WRITEABLE"):
            values.setflags(write=True)
        base: Any = values.base  # a plain batch's arrays lie in bytes (never writable)
        assert base is None or type(base) is bytes or not base.flags.writeable
    if isinstance(given, np.ndarray):
        assert not np.shares_memory(kernel.target, given)
        assert given.flags.writeable  # the caller's array is left as it was
