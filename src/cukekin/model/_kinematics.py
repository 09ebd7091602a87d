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

import functools
import weakref
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from .._core.kin import DHKernel
from .._typing import FloatArray
from .._validate import as_float_array
from ._dh import DHTable, exact_cos_sin
from ._pinocchio import core_fk, core_jacobian
from ._rows import over_rows

__all__ = ["Kinematics", "batch_fk", "batch_jacobian", "batch_q", "choose_kinematics", "dh_kernel"]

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
    """Validate joint values for the kernels, like :meth:`cukekin.Arm.check_q` but finiteness.

    The same checks and errors, less the finiteness test: the kernels prove it in
    their own pass over the rows (:func:`cukekin.model._rows.over_rows` raises the
    same :class:`~cukekin.NonFiniteError`), so a batch is read once, not twice.
    Only for ``q`` that goes on to a checking kernel (:func:`batch_fk`,
    :func:`batch_jacobian`, the cucumber arm's).

    Args:
        q: Joint values [rad], shape ``(..., n)``.
        n: The number of joints.

    Returns:
        ``q`` as a float64 array (a view when no conversion was needed).

    Raises:
        ShapeError, InvalidArgumentError: as ``check_q``.
    """
    return as_float_array(q, "q", last=n, finite=False)


def batch_fk(table: DHTable, q: FloatArray) -> FloatArray:
    """Base-to-tool transforms of a batch.

    Args:
        table: The arm.
        q: Joint values [rad], shape ``(..., n)``, validated (:func:`batch_q`).

    Returns:
        Transforms, shape ``(..., 4, 4)``, a new array.

    Raises:
        NonFiniteError: ``q`` holds NaN or an infinity (the kernel's report).
    """
    return over_rows(dh_kernel(table).fk, q, (4, 4))


def batch_jacobian(table: DHTable, q: FloatArray) -> FloatArray:
    """Tool-point Jacobians of a batch, in base-frame axes.

    Args:
        table: The arm.
        q: Joint values [rad], shape ``(..., n)``, validated (:func:`batch_q`).

    Returns:
        Jacobians, shape ``(..., 6, n)``: rows are the linear velocity of the
        tool point, then the angular velocity, both in base-frame axes
        (Pinocchio's LOCAL_WORLD_ALIGNED).

    Raises:
        NonFiniteError: ``q`` holds NaN or an infinity (the kernel's report).
    """
    return over_rows(dh_kernel(table).jacobian, q, (6, table.n))


def _no_single(q: Any) -> None:
    """The single-configuration path of an arm that has none: always the batch path."""
    return None


class Kinematics(NamedTuple):
    """An arm's FK and Jacobian kernels, chosen once when the arm is made.

    Attributes:
        fk1: One tool transform ``(4, 4)`` of a plain ``q`` ``(n,)``, or None
            (then :attr:`rows` and :attr:`fk` run).
        jacobian1: One Jacobian ``(6, nv)`` of a plain ``q``, or None.
        rows: Validates joint values ``(..., n)`` for the two batch kernels.
        fk: Tool transforms ``(..., 4, 4)`` of validated rows.
        jacobian: Jacobians ``(..., 6, nv)`` of validated rows.
    """

    fk1: Callable[[Any], FloatArray | None]
    jacobian1: Callable[[Any], FloatArray | None]
    rows: Callable[[Any], FloatArray]
    fk: Callable[[FloatArray], FloatArray]
    jacobian: Callable[[FloatArray], FloatArray]


def choose_kinematics(
    table: DHTable | None,
    core: Any,
    tool_id: int,
    unit_joints: bool,
    check_q: Callable[[Any], FloatArray],
) -> Kinematics:
    """The FK and Jacobian kernels of an arm, chosen once when it is made.

    A D-H arm: the compiled D-H product; an arm with unit-norm joints ((cos, sin)
    pairs, quaternions): the compiled chain, always through ``check_q`` (no
    single-configuration entry skips those checks); any other: the compiled chain of
    the tool frame (or Pinocchio's algorithms), through :func:`batch_q`. Every batch
    kernel proves ``q`` finite in its own pass (:func:`cukekin.model._rows.over_rows`).

    Args:
        table: The arm's D-H table, or None.
        core: The arm's compiled model (``_core.robot.Robot``).
        tool_id: The tool frame's index.
        unit_joints: Whether a joint's configuration is a unit vector.
        check_q: The arm's validation of joint values ``(..., nq)``.

    Returns:
        The :class:`Kinematics`.
    """
    if table is not None:
        kernel = dh_kernel(table)
        n = table.n
        return Kinematics(
            kernel.fk1,
            kernel.jacobian1,
            lambda q: batch_q(q, n),
            functools.partial(batch_fk, table),
            functools.partial(batch_jacobian, table),
        )
    nv, nq = int(core.nv), int(core.nq)
    return Kinematics(
        _no_single if unit_joints else functools.partial(core.fk1, tool_id),
        _no_single if unit_joints else functools.partial(core.jacobian1, tool_id),
        check_q if unit_joints else lambda q: batch_q(q, nq),
        functools.partial(core_fk, core, tool_id),
        lambda q: core_jacobian(core, tool_id, q, nv),
    )
