"""The one flatten -> allocate -> call -> reshape wrapper (cukekin.model._rows)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin._validate import check_finite
from cukekin.model._rows import RowKernel, over_rows


def _double(scale: float, rows: np.ndarray, out: np.ndarray) -> int:
    assert rows.flags.c_contiguous and rows.dtype == np.float64 and rows.ndim == 2
    assert out.shape[0] == rows.shape[0]
    out[...] = scale * rows.sum(axis=1)[:, None, None]
    return -1  # a kernel's report: no non-finite row


def _reports(row: int) -> RowKernel:
    """A kernel that says ``row`` is the first non-finite row, whatever the rows hold."""

    def kernel(rows: np.ndarray, out: np.ndarray) -> int:
        out[...] = 0.0
        return row

    return kernel


@pytest.mark.parametrize("batch", [(), (1,), (3, 5), (0,), (2, 0, 3)])
def test_over_rows_puts_the_batch_axes_back(batch: tuple[int, ...]) -> None:
    q = np.arange(float(np.prod(batch, dtype=int) * 3)).reshape(*batch, 3)
    out = over_rows(_double, q, (2, 2), 2.0)
    assert out.shape == (*batch, 2, 2)
    np.testing.assert_array_equal(out, np.broadcast_to(2.0 * q.sum(-1)[..., None, None], out.shape))


def test_over_rows_takes_strided_batches_and_zero_joints() -> None:
    q = np.asfortranarray(np.arange(24.0).reshape(4, 6))[:, ::2]
    np.testing.assert_array_equal(over_rows(_double, q, (1, 1), 1.0)[:, 0, 0], q.sum(-1))
    assert over_rows(_double, np.zeros((3, 0)), (1, 1), 1.0).shape == (3, 1, 1)


def test_over_rows_refuses_a_huge_output_naming_q() -> None:
    q = np.broadcast_to(np.zeros(1), (2**20, 1))
    with pytest.raises(ck.InvalidArgumentError, match="q"):
        over_rows(_double, q, (2**12, 2**12), 1.0)


def test_a_batch_too_big_for_memory_gets_our_error_not_numpys() -> None:
    """Review of 18 Dec: numpy's MemoryError leaked from a batch under MAX_ELEMENTS."""
    code = (
        "import resource, sys, numpy as np, cukekin as ck\n"
        "arm = ck.CucumberArm()\n"
        "resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))\n"
        "try:\n"
        "    arm.fk(np.broadcast_to([0.1, 0.2, 0.3, 0.4], (2**25, 4)))\n"
        "except ck.InvalidArgumentError as e:\n"
        "    sys.exit(0 if 'memory' in str(e) and str(e).startswith('q: ') else 1)\n"
        "sys.exit(2)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]


def test_the_kernels_report_raises_naming_the_argument_and_the_entry() -> None:
    q = np.zeros((2, 3, 4))
    q[1, 0, 2] = -np.inf
    with pytest.raises(ck.NonFiniteError, match=r"^angles: .*got -inf at index \(1, 0, 2\)$"):
        over_rows(_reports(3), q, (2,), name="angles")


def test_a_report_numpy_cannot_confirm_is_still_refused() -> None:
    with pytest.raises(ck.NonFiniteError, match=r"^q: .*non-finite row 1"):
        over_rows(_reports(1), np.zeros((2, 4)), (2,))


def test_with_no_name_the_report_is_ignored_and_the_rows_come_back() -> None:
    out = over_rows(_reports(0), np.full((2, 4), np.nan), (2,), name=None)
    assert out.shape == (2, 2)


@settings(max_examples=200, deadline=None)
@given(
    batch=st.lists(st.integers(1, 4), min_size=0, max_size=3),
    n=st.integers(1, 5),
    data=st.data(),
)
def test_the_error_is_check_finites_for_the_same_array(
    batch: list[int], n: int, data: st.DataObject
) -> None:
    """The kernel's first bad row gives the words ``check_finite`` gives the whole array."""
    size = int(np.prod(batch, dtype=int)) * n
    q = np.zeros(size)
    for index in data.draw(st.sets(st.integers(0, size - 1), min_size=1, max_size=4)):
        q[index] = data.draw(st.sampled_from([np.nan, np.inf, -np.inf]))
    q = q.reshape(*batch, n)
    first = int(np.flatnonzero(~np.isfinite(q.reshape(-1, n)).all(axis=1))[0])
    with pytest.raises(ck.NonFiniteError) as expected:
        check_finite(q, "q")
    with pytest.raises(ck.NonFiniteError) as got:
        over_rows(_reports(first), q, (1,))
    assert str(got.value) == str(expected.value)
