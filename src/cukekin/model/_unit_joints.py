"""Joints whose configuration entries form a unit vector, and the check that they do.

A continuous (unbounded revolute) joint takes ``(cos, sin)``, a spherical joint
and the rotation of a free flyer a unit quaternion, a planar joint its rotation
as ``(cos, sin)``. Pinocchio composes whatever it is given, so a non-unit
value makes ``fk`` a non-rigid transform. :meth:`cukekin.Arm.check_q` refuses
one whose norm is off 1 by more than :func:`unit_tolerance` of the input's
dtype (normalise it first, e.g. with ``pinocchio.normalize``); an arm without
such joints pays nothing.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import FloatArray

__all__ = ["UNIT_TOLERANCE", "UnitSpan", "check_unit_spans", "unit_spans", "unit_tolerance"]

UNIT_TOLERANCE = 1e-9
"""The most ``| |v| - 1 |`` a ``(cos, sin)`` pair or a quaternion of a float64 ``q`` may have."""

_ROUNDING_EPS = 16
"""A narrower float's tolerance in its epsilons: rounding a unit vector's entries to
float32 moves its norm by about one epsilon (1.2e-7), its own normalisation by a few."""


def unit_tolerance(dtype: Any) -> float:
    """The most ``| |v| - 1 |`` a unit vector of ``q`` given in ``dtype`` may have.

    Args:
        dtype: The dtype the caller's ``q`` came in (None: not an array, e.g. a
            list of Python floats).

    Returns:
        :data:`UNIT_TOLERANCE` (1e-9) for float64 and for anything not a float
        array; for float32, 16 of its epsilons (1.9e-6, far below a real
        off-circle value), since its rounding alone exceeds 1e-9. A float
        coarser than float32 (float16) gets float32's bound, not 16 of its own
        epsilons (1.6e-2, which let a pair 1.4% off the circle through, its FK
        no rotation): such a ``q`` is refused unless its pairs are that exact.
    """
    kind = getattr(dtype, "kind", None)
    if kind != "f":
        return UNIT_TOLERANCE
    eps = min(float(np.finfo(dtype).eps), float(np.finfo(np.float32).eps))
    return max(UNIT_TOLERANCE, _ROUNDING_EPS * eps)


UnitSpan = tuple[int, int, str]
"""``(start, stop, joint)``: ``q[..., start:stop]`` must be a unit vector."""

# Where the unit vector sits in each such joint's entries: (offset, length).
_UNIT_PART = {
    "JointModelFreeFlyer": (3, 4),
    "JointModelSpherical": (0, 4),
    "JointModelPlanar": (2, 2),
    "JointModelRUBX": (0, 2),
    "JointModelRUBY": (0, 2),
    "JointModelRUBZ": (0, 2),
    "JointModelRevoluteUnboundedUnaligned": (0, 2),
}


def _spans_of(joint: Any, start: int, name: str) -> list[UnitSpan]:
    kind = joint.shortname()
    if kind == "JointModelComposite":
        spans: list[UnitSpan] = []
        offset = start
        for part in joint.extract().joints:
            spans += _spans_of(part, offset, name)
            offset += int(part.nq)
        return spans
    if kind not in _UNIT_PART:
        return []
    at, length = _UNIT_PART[kind]
    return [(start + at, start + at + length, name)]


def unit_spans(model: Any) -> tuple[UnitSpan, ...]:
    """The slices of ``q`` that must be unit vectors, in a ``pinocchio.Model``.

    Args:
        model: The model.

    Returns:
        One ``(start, stop, joint name)`` per such joint, in ``q``'s order;
        empty for an arm of revolute and prismatic joints.
    """
    spans: list[UnitSpan] = []
    for j in range(1, model.njoints):
        spans += _spans_of(model.joints[j], int(model.joints[j].idx_q), str(model.names[j]))
    return tuple(spans)


def check_unit_spans(
    values: FloatArray,
    spans: tuple[UnitSpan, ...],
    name: str,
    tolerance: float = UNIT_TOLERANCE,
) -> None:
    """Refuse ``values`` ``(..., nq)`` if a span of it is no unit vector.

    Args:
        values: Joint values, already checked to be ``(..., nq)`` float64.
        spans: From :func:`unit_spans`.
        name: The argument's name, for the message.
        tolerance: The most ``| |v| - 1 |`` allowed (:func:`unit_tolerance` of
            the caller's dtype).

    Raises:
        InvalidArgumentError: a span's norm is off 1 by more than ``tolerance``
            or not finite; names ``name``, the joint and the entries.
    """
    for start, stop, joint in spans:
        norm = np.sqrt(
            np.einsum("...i,...i->...", values[..., start:stop], values[..., start:stop])
        )
        bad = ~(np.abs(norm - 1.0) <= tolerance)
        if bad.any():
            at = tuple(int(i) for i in np.argwhere(bad)[0])
            raise InvalidArgumentError(
                name,
                f"a unit vector in {name}[..., {start}:{stop}] for joint {joint!r} "
                f"(| |v| - 1 | <= {tolerance:g}; normalise it, e.g. pinocchio.normalize)",
                f"norm {float(norm[at])!r}" + (f" at index {at}" if at else ""),
            )
