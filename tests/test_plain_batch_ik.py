"""A plain batch (a C-contiguous float64 array, a float pitch): one kernel call, the same rows.

``Solver.solve_plain`` reads the targets in place and makes the solution's sealed arrays
itself (issue 32: a batch of 1-64 targets cost ~5 us beyond its rows, most of it the
Python front's arrays). Every row must equal what the checked path (``Solver.solve`` on
arrays the front allocates) gives, bit for bit, and anything not plain must fall back.
"""

from __future__ import annotations

import math
import sys
from fractions import Fraction
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cukekin as ck
from cukekin.model._ik_solution import _is_sealed

ARM = ck.CucumberArm()
CORE = ARM.ik_solver._core

_COORD = st.one_of(
    st.floats(-1.2, 1.2),
    st.sampled_from([0.0, -0.0, math.nan, math.inf, -math.inf, 1e300, 5e-324]),
)


def _checked(rows: np.ndarray, pitch: float) -> tuple[np.ndarray, np.ndarray]:
    """q and status of ``rows`` (n, 3) through the checked path's kernel entry."""
    n = rows.shape[0]
    q, status = np.empty((n, 4)), np.empty(n, np.int8)
    CORE.solve(np.ascontiguousarray(rows), np.array([pitch]), None, q, status, None)
    return q, status


@settings(deadline=None, max_examples=60)
@given(
    hnp.arrays(
        np.float64,
        st.sampled_from([(1, 3), (2, 3), (64, 3), (2, 5, 3), (1, 1, 1, 3)]),
        elements=_COORD,
    ),
    st.floats(-1.0, 1.0),
)
def test_the_plain_batch_is_the_checked_paths_rows(target: np.ndarray, pitch: float) -> None:
    plain = CORE.solve_plain(target, pitch)
    assert plain is not None
    copy, q, status = plain
    batch = target.shape[:-1]
    assert copy.shape == target.shape and q.shape == (*batch, 4) and status.shape == batch
    assert [copy.dtype, q.dtype, status.dtype] == [np.dtype(np.float64)] * 2 + [np.dtype(np.int8)]
    reference_q, reference_status = _checked(target.reshape(-1, 3), pitch)
    assert np.array_equal(q.reshape(-1, 4), reference_q, equal_nan=True)
    assert np.array_equal(status.reshape(-1), reference_status)
    assert np.array_equal(copy, target, equal_nan=True)
    for array in plain:
        assert _is_sealed(array)  # a read-only view of a read-only owner
        assert array.flags.c_contiguous
        assert not np.shares_memory(array, target)
    solution = ARM.ik(target, pitch=pitch)
    assert np.array_equal(solution.q, q, equal_nan=True)
    assert np.array_equal(solution.status, status)
    assert solution.pitch == pitch and type(solution.pitch) is float


def test_the_solution_keeps_the_values_it_solved() -> None:
    target = np.array([[0.7, 0.2, 0.67], [0.6, 0.1, 0.5]])
    solution = ARM.ik(target)
    before = solution.q.copy()
    target[:] = 0.0  # the caller's array changes afterwards
    assert target.flags.writeable
    np.testing.assert_array_equal(solution.target, [[0.7, 0.2, 0.67], [0.6, 0.1, 0.5]])
    np.testing.assert_array_equal(solution.q, before)
    assert float(np.max(solution.residual[solution.ok])) < 1e-9
    for values in (solution.target, solution.q, solution.status):
        with pytest.raises(ValueError, match="WRITEABLE"):
            values.setflags(write=True)


def _not_plain() -> dict[str, tuple[Any, Any]]:
    rows = np.array([[0.7, 0.2, 0.67], [0.6, 0.1, 0.4], [math.nan, 0.0, 0.5]])
    unaligned = np.zeros(8 * 9 + 1, np.uint8)[1:].view(np.float64).reshape(3, 3)
    unaligned[...] = rows

    class Sub(np.ndarray):
        pass

    return {
        "float32": (rows.astype(np.float32), 0.0),
        "fortran": (np.asfortranarray(rows), 0.0),
        "strided": (np.repeat(rows, 2, axis=0)[::2], 0.0),
        "unaligned": (unaligned, 0.0),
        "swapped": (rows.astype(rows.dtype.newbyteorder()), 0.0),
        "subclass": (rows.view(Sub), 0.0),
        "list": (rows.tolist(), 0.0),
        "int pitch": (rows, 0),
        "numpy pitch": (rows, np.float64(0.0)),
        "nan pitch": (rows, math.nan),
        "inf pitch": (rows, math.inf),
        "array pitch": (rows, np.zeros(3)),
        "one target": (rows[0].copy(), 0.0),
        "empty": (np.zeros((0, 3)), 0.0),
        "empty leading": (np.zeros((2, 0, 3)), 0.0),
        "last axis 4": (np.zeros((2, 4)), 0.0),
        "object": (rows.astype(object), 0.0),
        "0-d": (np.array(0.5), 0.0),
        "none": (None, 0.0),
    }


@pytest.mark.parametrize("name", sorted(_not_plain()))
def test_anything_not_plain_falls_back_to_the_checked_path(name: str) -> None:
    target, pitch = _not_plain()[name]
    assert CORE.solve_plain(target, pitch) is None
    try:
        solution = ARM.ik(target, pitch=pitch)
    except ck.CukekinError:
        return  # the checked path refuses it (a shape, a value): its own tests say how
    rows = np.asarray(target, dtype=np.float64).reshape(-1, 3)
    pitches = np.broadcast_to(np.asarray(pitch, np.float64), rows.shape[:1])
    for k, row in enumerate(rows):
        q, status = _checked(row[None, :], float(pitches[k]))
        assert np.array_equal(np.reshape(solution.q, (-1, 4))[k], q[0], equal_nan=True)
        assert int(np.reshape(solution.status, -1)[k]) == int(status[0])


def test_a_big_plain_batch_runs_on_threads_with_the_same_rows() -> None:
    rng = np.random.default_rng(3)
    target = rng.uniform((0.3, -0.5, 0.0), (0.9, 0.5, 0.9), (40_000, 3))  # > 16384 rows
    target[::97] = math.nan
    plain = CORE.solve_plain(target, 0.25)
    assert plain is not None
    q, status = _checked(target, 0.25)
    assert np.array_equal(plain[1], q, equal_nan=True) and np.array_equal(plain[2], status)


def test_strict_raises_for_the_first_unsolved_row() -> None:
    target = np.array([[0.7, 0.2, 0.67], [2.0, 0.0, 0.3]])
    with pytest.raises(ck.UnreachableTarget, match="annulus"):
        ARM.ik(target, strict=True)
    assert ARM.ik(target[:1], strict=True).all_ok


def test_no_reference_is_leaked() -> None:
    target = np.array([[0.7, 0.2, 0.67]] * 8)
    before = sys.getrefcount(target)
    for _ in range(1000):
        CORE.solve_plain(target, 0.0)
        ARM.ik(target)
    assert sys.getrefcount(target) == before
    plain = CORE.solve_plain(target, 0.0)
    assert plain is not None
    assert [sys.getrefcount(plain[k]) for k in range(3)] == [2, 2, 2]  # the tuple's, the call's
    assert [sys.getrefcount(plain[k].base) for k in range(3)] == [2, 2, 2]  # the view's, the call's


def _make_writable(array: np.ndarray) -> bool:
    """Whether ``array`` or any array it is a view of can be switched back to writable."""
    node: Any = array
    while isinstance(node, np.ndarray):
        try:
            node.setflags(write=True)
        except ValueError:
            node = node.base
            continue
        return True
    return False


@pytest.mark.parametrize("shape", [(2, 3), (5, 2, 3), (20_000, 3)])  # on this thread and threaded
def test_no_route_writes_into_a_plain_solution(shape: tuple[int, ...]) -> None:
    # The arrays' owners were read-only ndarrays that owned their data: .base.setflags(
    # write=True) made them writable again, and a write changed the solution's q and status.
    target = np.full(shape, 0.5)
    solution = ARM.ik(target)
    arrays = (solution.target, solution.q, solution.status)
    before = [a.copy() for a in arrays]
    plain = CORE.solve_plain(target, 0.0)
    assert plain is not None
    made: tuple[np.ndarray, ...] = (*arrays, *plain)
    for array in made:
        assert not _make_writable(array)
        assert memoryview(array.data).readonly and _is_sealed(array)
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 0
    for kept, old in zip(arrays, before, strict=True):
        np.testing.assert_array_equal(kept, old)
    assert solution.ok.all() and float(np.max(solution.residual)) < 1e-9
    np.testing.assert_array_equal(ARM.ik(np.asfortranarray(target)).q, solution.q)


@pytest.mark.parametrize("pitch", [Fraction(1, 3), np.float32(0.25), 1, np.array(-0.125)])
def test_a_real_scalar_pitch_of_any_type_is_one_float(pitch: Any) -> None:
    # A Fraction (a numbers.Real that is no int, float or numpy scalar) became an array of
    # per-target pitches, where an int or a 0-d array gives the float.
    target = np.array([[0.7, 0.2, 0.67], [0.6, 0.1, 0.5]])
    solution = ARM.ik(target, pitch=pitch)
    assert type(solution.pitch) is float and solution.pitch == float(pitch)
    reference = ARM.ik(target, pitch=float(pitch))
    np.testing.assert_array_equal(solution.q, reference.q)
    assert type(solution[0].pitch) is float and type(ARM.ik(target[0], pitch=pitch).pitch) is float
