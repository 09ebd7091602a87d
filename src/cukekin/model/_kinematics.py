"""Forward kinematics and Jacobians of a D-H table, compiled (``cukekin._core.kin``).

The batch and single-configuration paths of :class:`cukekin.Arm`: one C++
kernel per table serves both (src/core/kinematics/dh.cpp). The table's twists
and offsets enter as exact cosines and sines (:func:`exact_cos_sin`: a 90 deg
twist is exactly 0 and 1), and each joint's own angle is reduced exactly before
it is composed with its offset, so angles of any size keep full precision.
The numpy implementation it replaced is the tests' oracle
(tests/reference_kinematics.py).
"""

from __future__ import annotations

import math
import weakref
from typing import Any

import numpy as np

from .._core.kin import DHKernel
from .._typing import FloatArray
from .._validate import as_float_array, check_finite
from ._dh import DHTable, exact_cos_sin
from ._rows import over_rows

__all__ = ["batch_fk", "batch_jacobian", "batch_q", "dh_kernel"]

_KERNELS: weakref.WeakKeyDictionary[DHTable, DHKernel] = weakref.WeakKeyDictionary()


def dh_kernel(table: DHTable) -> DHKernel:
    """The compiled kernel of ``table`` (made once per table, then cached).

    Args:
        table: The arm's D-H table.

    Returns:
        A ``cukekin.DHKernel``.
    """
    kernel = _KERNELS.get(table)
    if kernel is None:
        alpha = [exact_cos_sin(link.alpha) for link in table.links]
        theta = [exact_cos_sin(link.theta) for link in table.links]
        kernel = DHKernel(
            table.convention == "modified",
            [link.a for link in table.links],
            [link.d for link in table.links],
            [c for c, _ in alpha],
            [s for _, s in alpha],
            [c for c, _ in theta],
            [s for _, s in theta],
            np.ascontiguousarray(table.transform_dh0_to_base, dtype=np.float64),
            np.ascontiguousarray(table.transform_tool_to_dhn, dtype=np.float64),
        )
        _KERNELS[table] = kernel
    return kernel


def batch_q(q: Any, n: int) -> FloatArray:
    """Validate joint values for the kernels, like :meth:`cukekin.Arm.check_q`.

    The same checks and errors, with the finiteness test done as one sum
    (NaN and infinities propagate through it, and it allocates nothing); only
    a non-finite sum, from a bad entry or an overflow of finite ones, takes
    the element-wise check that names the entry.

    Args:
        q: Joint values [rad], shape ``(..., n)``.
        n: The number of joints.

    Returns:
        ``q`` as a float64 array (a view when no conversion was needed).

    Raises:
        ShapeError, InvalidArgumentError, NonFiniteError: as ``check_q``.
    """
    array = as_float_array(q, "q", last=n, finite=False)
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is checked below
        total = float(np.add.reduce(array, axis=None))
    if not math.isfinite(total):
        check_finite(array, "q")
    return array


def batch_fk(table: DHTable, q: FloatArray) -> FloatArray:
    """Base-to-tool transforms of a batch.

    Args:
        table: The arm.
        q: Joint values [rad], shape ``(..., n)``, validated and finite.

    Returns:
        Transforms, shape ``(..., 4, 4)``, a new array.
    """
    return over_rows(dh_kernel(table).fk, q, (4, 4))


def batch_jacobian(table: DHTable, q: FloatArray) -> FloatArray:
    """Tool-point Jacobians of a batch, in base-frame axes.

    Args:
        table: The arm.
        q: Joint values [rad], shape ``(..., n)``, validated and finite.

    Returns:
        Jacobians, shape ``(..., 6, n)``: rows are the linear velocity of the
        tool point, then the angular velocity, both in base-frame axes
        (Pinocchio's LOCAL_WORLD_ALIGNED).
    """
    return over_rows(dh_kernel(table).jacobian, q, (6, table.n))
