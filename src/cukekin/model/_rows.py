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

A large output (:data:`~cukekin._core.kin.STREAM_BYTES` or more) comes from the
compiled core's output pool (:func:`output_array`, common/output_pool.hpp): a mapping
that starts on a 2 MB boundary, so that every page of it is a huge page (numpy's
``np.empty`` starts 16 bytes past glibc's mapping, and its first and last 2 MB then fault
in as 4 kB pages), and that goes back to the pool when the caller drops the result's last
view. The next call of a fitting size then writes memory that is mapped already: no page
faults, no zeroing of fresh pages (the whole of the fill's floor on the 2-core VM:
docs/performance.md). A caller that keeps every result gets fresh memory each call, as
before. The kernel's threads touch a fresh output's pages first, each its own rows, with
ordinary stores, and stream into a recycled one (common/stream.hpp's ``stream_into`` asks
the pages themselves: mincore).
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from .._core.kin import OUTPUT_ALIGN, STREAM_BYTES, output
from .._errors import NonFiniteError
from .._typing import FloatArray
from .._validate import MAX_ELEMENTS, out_of_memory, refuse_beyond_memory, result_array

__all__ = ["RowKernel", "non_finite_row", "output_array", "over_rows"]

HUGE_PAGE: int = OUTPUT_ALIGN
"""The transparent huge page's size on x86-64 [bytes]: large outputs start on a multiple
(the output pool's alignment, common/output_pool.hpp's ``kOutputAlign``)."""


def output_array(shape: tuple[int, ...]) -> FloatArray:
    """A fresh float64 output of ``shape``; a large one from the compiled output pool.

    An output of :data:`~cukekin._core.kin.STREAM_BYTES` or more is a C-contiguous array
    on a 2 MB aligned, huge-page eligible mapping of the pool (``cukekin._core.kin.output``):
    one the caller dropped before, where one of a fitting size is kept, else a fresh one.
    It goes back to the pool (bounded: ``CUKEKIN_OUTPUT_CACHE_MB``, 0 to keep nothing) when
    its last view dies. A small one is ``np.empty``'s.

    Args:
        shape: The output's shape.

    Returns:
        An uninitialised C-contiguous float64 array of ``shape``, writeable. A large one
        does not own its data (its base is the pool's capsule); a small one is
        ``np.empty``'s own (the public calls reshape either into their result, a view).

    Raises:
        InvalidArgumentError: it would exceed ``MAX_ELEMENTS`` numbers, or this machine's
            memory (named ``q``).
    """
    size = math.prod(shape)
    if size > MAX_ELEMENTS:
        return result_array(shape)  # refuses it, as for any other result
    refuse_beyond_memory("q", 8 * size, shape)
    try:
        if size * 8 < STREAM_BYTES:  # small: np.empty itself (result_array would count again)
            return np.empty(shape)
        return output(shape)
    except MemoryError:
        raise out_of_memory("q", shape) from None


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
    outputs = rows * math.prod(shape)
    if not q.flags.c_contiguous and outputs <= MAX_ELEMENTS:  # the output and q's copy below
        refuse_beyond_memory("q", 8 * (outputs + q.size), (rows, *shape))
    out = output_array((rows, *shape))  # refused before anything is copied
    # Every error below drops `out` (and the copy of q) before it leaves: a traceback holds
    # this frame, so a caller who keeps the error (a list of failures, the REPL's
    # sys.last_value) would keep the output, a block out of the pool, alive with it.
    try:
        flat = np.ascontiguousarray(q.reshape(rows, n))
    except MemoryError:
        del out
        raise out_of_memory("q", (rows, n)) from None
    try:
        bad = kernel(*args, flat, out)
    except BaseException:  # Ctrl-C's KeyboardInterrupt, a kernel's MemoryError
        del out, flat
        raise
    if bad >= 0 and name is not None:
        error = non_finite_row(flat, q.shape[:-1], bad, name)
        del out, flat
        raise error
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
