"""Velocity (resolved-rate) IK: joint rates for a tool twist, damped least squares.

With the tool Jacobian ``J`` (rows [v; w], base-frame axes, as
:meth:`Arm.jacobian`), a row selection or weighting ``W`` (the mask) and a
damping ``lambda``::

    dq = (J^T W J + lambda^2 I)^-1 J^T W twist

This is the least-squares joint rate (exact when the twist is one the arm can
make) that stays bounded near singularities, where plain inversion would
command unbounded speeds: its size is at most ``|twist| / (2 lambda)``.

The cucumber arm has 4 joints, so of the 6 twist components it follows 4:
the tool point's linear velocity ``v`` (3) and the pitch rate, the rate of
theta2 + theta3 + theta4 (1), which appears in ``w`` as a rotation about the
horizontal shoulder axis ``z1`` (``jacobian(q)[3:, 1]``). Its yaw rate ``w_z``
is not free (it is the waist rate the position demands) and it cannot roll.
Follow position plus pitch rate with ``mask=(1, 1, 1, 1, 1, 0)`` and
``w_xy = pitch_rate * z1_xy``; position alone with ``mask=(1, 1, 1, 0, 0, 0)``
gives the smallest joint rates, which let the pitch drift.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_float_array_or_bool

__all__ = ["joint_velocity"]


def _weights(mask: ArrayLike | None) -> FloatArray:
    if mask is None:
        return np.ones(6)
    array = mask if isinstance(mask, np.ndarray) else as_float_array_or_bool(mask, "mask")
    if array.dtype == np.bool_:
        array = array.astype(np.float64)
    weights = as_float_array(array, "mask", expected="6 booleans or weights >= 0 for [v; w]")
    if weights.shape != (6,):
        raise ShapeError(
            "mask", "6 booleans or weights for the rows [v; w]", f"shape {weights.shape}"
        )
    if not (weights >= 0.0).all() or not weights.any():
        raise InvalidArgumentError("mask", "weights >= 0, not all 0", repr(weights.tolist()))
    return weights


def joint_velocity(
    jacobian: Callable[[FloatArray], FloatArray],
    angles: FloatArray,
    twist: ArrayLike,
    *,
    mask: ArrayLike | None,
    damping: float,
) -> FloatArray:
    """What :meth:`cukekin.Arm.joint_velocity` returns (it documents the arguments).

    Args:
        jacobian: The arm's Jacobian of checked joint values (``Arm.jacobian``).
        angles: Checked joint values [rad], shape ``(..., n)``.
        twist: Tool twist ``[v; w]`` in base-frame axes, shape ``(..., 6)``.
        mask: 6 booleans or weights >= 0, or None.
        damping: lambda >= 0.

    Returns:
        Joint rates [rad/s], shape ``(..., n)``.
    """
    velocity = as_float_array(twist, "twist", last=6)
    weights = _weights(mask)
    lam = as_float(damping, "damping", nonnegative=True, maximum=1e150)  # lambda^2 finite
    try:
        batch = np.broadcast_shapes(angles.shape[:-1], velocity.shape[:-1])
    except ValueError:
        raise ShapeError(
            "twist", f"a shape broadcastable with q {angles.shape}", f"shape {velocity.shape}"
        ) from None
    raw = jacobian(angles)
    n = raw.shape[-1]  # nv: rates have one entry per velocity
    jac = np.broadcast_to(raw, (*batch, 6, n))
    with np.errstate(over="ignore", invalid="ignore"):  # huge inputs: refused below
        weighted = jac * weights[:, None]
        normal = np.swapaxes(jac, -1, -2) @ weighted  # J^T W J
        normal = normal + (lam * lam) * np.eye(n)
        rhs = np.swapaxes(weighted, -1, -2) @ np.broadcast_to(velocity, (*batch, 6))[..., None]
    if lam == 0.0 and normal.size and not (np.linalg.cond(normal) < 1e12).all():
        raise InvalidArgumentError(
            "damping", "a damping > 0 at a singular configuration (J^T W J is singular)", "0.0"
        )
    try:
        rates = np.linalg.solve(normal, rhs)[..., 0]
    except np.linalg.LinAlgError:
        raise InvalidArgumentError(
            "damping", "a damping > 0 at a singular configuration", repr(lam)
        ) from None
    if not np.isfinite(rates).all():
        if lam == 0.0:
            raise InvalidArgumentError("damping", "a damping > 0 (the rates overflow)", "0.0")
        raise InvalidArgumentError(
            "twist",
            "a twist and mask whose joint rates (at this damping) are within float64's range",
            f"largest |twist| {float(np.abs(velocity).max())!r}, "
            f"largest mask weight {float(weights.max())!r}",
        )
    result: FloatArray = np.asarray(rates, dtype=np.float64)
    return result
