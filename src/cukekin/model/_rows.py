"""One batch through a row kernel: flatten ``(..., n)`` to rows, allocate, call, reshape.

Every batch path of the compiled kinematics (a D-H table's, the cucumber arm's,
a URDF arm's) hands its kernel C-contiguous float64 rows and a fresh output,
and gives the caller the output with the batch axes put back. The kernel's own
pass over the rows is the finiteness proof: it returns the first row holding a
NaN or an infinity (or -1), and :func:`over_rows` raises the
:class:`~cukekin.NonFiniteError` that :func:`cukekin._validate.check_finite`
raises for the same array, so the front makes no pass of its own over ``q``.
The single-configuration paths (``fk1``, ``position1``, ``jacobian1``) do not
come here: they skip the reshapes.

A large output (:data:`~cukekin._core.kin.STREAM_BYTES` or more) starts on a 2 MB
boundary (:func:`output_array`): numpy's ``np.empty`` returns an address 16 bytes past
glibc's mapping, itself not 2 MB aligned, so that the output's first and last 2 MB are
faulted in as 4 kB pages (about 500 faults, each zeroing a page and filling a page-table
entry; 4 to 15 ms more kernel time a 192 MB call than into an aligned output, in a loop of
40 on the loaded 2-core VM: docs/performance.md), where an aligned output takes one
huge-page fault per 2 MB. The kernel's threads then touch the pages first, each its own
rows, with ordinary stores (common/stream.hpp says why not streaming ones). In a long
process glibc may serve even a large request from freed heap chunks before it maps
memory (their pages touched): ``stream_into`` asks the pages themselves (mincore), so
such an output is streamed, as any memory written before.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from .._core.kin import STREAM_BYTES
from .._errors import NonFiniteError
from .._typing import FloatArray
from .._validate import MAX_ELEMENTS, out_of_memory, result_array

__all__ = ["RowKernel", "non_finite_row", "output_array", "over_rows"]

HUGE_PAGE = 2 << 20
"""The transparent huge page's size on x86-64 [bytes]: large outputs start on a multiple."""


def output_array(shape: tuple[int, ...]) -> FloatArray:
    """A fresh float64 output of ``shape``; a large one starts on a :data:`HUGE_PAGE` boundary.

    An output of :data:`~cukekin._core.kin.STREAM_BYTES` or more is a C-contiguous view,
    2 MB aligned, into an array 4 MB longer (the extra is never touched, so it takes no
    memory, only address space): its pages are then all huge pages.

    Args:
        shape: The output's shape.

    Returns:
        An uninitialised C-contiguous float64 array of ``shape``, writeable, not owning its
        data (as a reshaped ``np.empty``: the public calls' results always were views).

    Raises:
        InvalidArgumentError: it would exceed ``MAX_ELEMENTS`` numbers, or this machine's
            memory (named ``q``).
    """
    size = math.prod(shape)
    if size > MAX_ELEMENTS:
        return result_array(shape)  # refuses it, as for any other result
    if size * 8 < STREAM_BYTES:  # small: np.empty itself (result_array would count again)
        try:
            return np.empty(shape)
        except MemoryError:
            raise out_of_memory("q", shape) from None
    pad = 2 * HUGE_PAGE // 8  # the head up to the first boundary, and a whole last huge page
    try:
        raw = np.empty(size + pad)
    except MemoryError:
        raise out_of_memory("q", shape) from None
    skip = (-raw.ctypes.data % HUGE_PAGE) // 8
    return raw[skip : skip + size].reshape(shape)


class RowKernel(Protocol):
    """A compiled kernel ``kernel(*args, rows, out)`` that fills ``out`` row by row.

    It returns the first row of ``rows`` holding a NaN or an infinity, or -1.
    """

    def __call__(self, *args: Any) -> int:
        """Fill ``out`` (``(m, ...)``) from ``rows`` (``(m, n)``), both the last arguments."""


def over_rows(
    kernel: RowKernel,
    q: FloatArray,
    shape: tuple[int, ...],
    *args: Any,
    name: str | None = "q",
) -> FloatArray:
    """``kernel(*args, rows, out)`` over a batch, with the batch axes put back.

    Args:
        kernel: The compiled kernel; it writes row ``i`` of ``out`` from row
            ``i`` of ``rows`` and returns the first non-finite row, or -1.
        q: Validated float64 joint values, shape ``(..., n)``; their
            finiteness is the kernel's to prove.
        shape: The shape of one output, e.g. ``(4, 4)`` for a transform.
        *args: Leading arguments of ``kernel`` (a tool frame's index).
        name: The argument's name in the error for a non-finite ``q``; None
            to accept non-finite rows (their outputs are then non-finite:
            the residual of an IK result whose failed rows are NaN).

    Returns:
        A new array of shape ``(..., *shape)``.

    Raises:
        InvalidArgumentError: the output would exceed ``MAX_ELEMENTS``, or the
            arrays do not fit in memory (named ``q``).
        NonFiniteError: ``q`` holds NaN or an infinity (with ``name``).
    """
    n = q.shape[-1]
    rows = math.prod(q.shape[:-1])
    out = output_array((rows, *shape))  # refused before anything is copied
    try:
        flat = np.ascontiguousarray(q.reshape(rows, n))
    except MemoryError:
        raise out_of_memory("q", (rows, n)) from None
    bad = kernel(*args, flat, out)
    if bad >= 0 and name is not None:
        raise non_finite_row(flat, q.shape[:-1], bad, name)
    return out.reshape(q.shape[:-1] + shape)


def non_finite_row(rows: FloatArray, batch: tuple[int, ...], row: int, name: str) -> NonFiniteError:
    """The error for the first non-finite entry of ``rows[row]``, as ``check_finite`` words it.

    Args:
        rows: The flattened values, shape ``(m, n)``.
        batch: The batch shape ``rows`` was flattened from (``m`` values in all).
        row: The first row holding a NaN or an infinity (the kernel's report).
        name: The argument's name.

    Returns:
        The :class:`~cukekin.NonFiniteError` naming the entry's full index,
        e.g. ``q: expected finite numbers, got nan at index (5, 0)``.
    """
    values = rows[row]
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size == 0:  # the kernel's report and numpy disagree: name the row, never accept it
        return NonFiniteError(name, "finite numbers", f"a non-finite row {row}")
    column = int(bad[0])
    where = (*(int(i) for i in np.unravel_index(row, batch)), column)
    return NonFiniteError(name, "finite numbers", f"{float(values[column])!r} at index {where}")
