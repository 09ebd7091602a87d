"""One batch through a row kernel: flatten ``(..., n)`` to rows, allocate, call, reshape.

Every batch path of the compiled kinematics (a D-H table's, the cucumber arm's,
a URDF arm's) hands its kernel C-contiguous float64 rows and a fresh output,
and gives the caller the output with the batch axes put back. The
single-configuration paths (``fk1``, ``position1``, ``jacobian1``) do not come
here: they skip the reshapes.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from .._typing import FloatArray
from .._validate import out_of_memory, result_array

__all__ = ["RowKernel", "over_rows"]


class RowKernel(Protocol):
    """A compiled kernel ``kernel(*args, rows, out)`` that fills ``out`` row by row."""

    def __call__(self, *args: Any) -> Any:
        """Fill ``out`` (``(m, ...)``) from ``rows`` (``(m, n)``), both the last arguments."""


def over_rows(kernel: RowKernel, q: FloatArray, shape: tuple[int, ...], *args: Any) -> FloatArray:
    """``kernel(*args, rows, out)`` over a batch, with the batch axes put back.

    Args:
        kernel: The compiled kernel; it writes row ``i`` of ``out`` from row
            ``i`` of ``rows``.
        q: Validated, finite float64 joint values, shape ``(..., n)``.
        shape: The shape of one output, e.g. ``(4, 4)`` for a transform.
        *args: Leading arguments of ``kernel`` (a tool frame's index).

    Returns:
        A new array of shape ``(..., *shape)``.

    Raises:
        InvalidArgumentError: the output would exceed ``MAX_ELEMENTS``, or the
            arrays do not fit in memory (named ``q``).
    """
    n = q.shape[-1]
    rows = math.prod(q.shape[:-1])
    out = result_array((rows, *shape))  # refused before anything is copied
    try:
        flat = np.ascontiguousarray(q.reshape(rows, n))
    except MemoryError:
        raise out_of_memory("q", (rows, n)) from None
    kernel(*args, flat, out)
    return out.reshape(q.shape[:-1] + shape)
