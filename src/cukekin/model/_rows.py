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
from .._validate import result_array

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
        InvalidArgumentError: the output would exceed ``MAX_ELEMENTS`` (named ``q``).
    """
    n = q.shape[-1]
    flat = np.ascontiguousarray(q.reshape(-1, n) if n else q.reshape(math.prod(q.shape[:-1]), 0))
    out = result_array((flat.shape[0], *shape))
    kernel(*args, flat, out)
    return out.reshape(q.shape[:-1] + shape)
