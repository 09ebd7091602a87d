"""How far the arm's shapes can move per joint step: the bound behind the path checks.

On a straight joint-space step ``dq`` every point ``p`` of the arm moves with
velocity ``sum_i J_i(p) dq_i``. For a revolute joint ``i``, ``|J_i(p)|`` is the
distance from ``p`` to the joint's axis, at most its distance ``R_i`` to the
joint's origin; for a prismatic joint it is 1. Along the kinematic tree ``R_i``
of a shape is at most the sum of the joint offsets from joint ``i`` to the
shape's joint, plus the shape's offset and its bounding radius (plus the
travel of the prismatic joints in between). So no point of the shape travels
farther than ``sum_i W[g, i] |dq_i|`` (triangle inequality), whatever the
configuration.

A self pair's distance does not change when a joint on both shapes' chains
moves (it carries the two rigidly): :func:`pair_weights` leaves those out.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import FloatArray
from ..model import Arm
from ._geometry import ArmShape

__all__ = ["motion_weights", "pair_weights"]


def _kind(shortname: str) -> str:
    """'revolute' (RX, RY, RZ, RevoluteUnaligned), 'prismatic' (PX, .., PrismaticUnaligned)."""
    name = shortname.removeprefix("JointModel")
    if name in ("RX", "RY", "RZ", "RevoluteUnaligned"):
        return "revolute"
    if name in ("PX", "PY", "PZ", "PrismaticUnaligned"):
        return "prismatic"
    return "other"


def motion_weights(arm: Arm, shapes: tuple[ArmShape, ...]) -> FloatArray:
    """``W`` of shape ``(S, n)``: shape ``g`` moves at most ``W[g] @ |dq|`` [m] on a step ``dq``.

    Raises:
        InvalidArgumentError: the arm has a joint other than a 1-dof revolute
            or prismatic one on a shape's chain, or a prismatic joint without
            finite limits.
    """
    model = arm.model
    weights = np.zeros((len(shapes), arm.n))
    offsets = [
        float(np.linalg.norm(model.jointPlacements[j].translation)) for j in range(model.njoints)
    ]
    for g, shape in enumerate(shapes):
        reach = float(np.linalg.norm(shape.transform_shape_to_joint[:3, 3])) + shape.bounding_radius
        joint = shape.joint
        while joint > 0:
            info = model.joints[joint]
            kind = _kind(info.shortname())
            if kind == "other" or info.nq != 1:
                raise InvalidArgumentError(
                    "arm",
                    "revolute or prismatic joints (the path check bounds their sweep)",
                    f"joint {model.names[joint]!r} of type {info.shortname()}",
                )
            column = int(info.idx_q)
            if kind == "revolute":
                weights[g, column] = reach
            else:
                weights[g, column] = 1.0
                travel = max(abs(float(arm.lower[column])), abs(float(arm.upper[column])))
                if not np.isfinite(travel):
                    raise InvalidArgumentError(
                        "arm", "prismatic joints with finite limits", repr(model.names[joint])
                    )
                reach += travel
            reach += offsets[joint]
            joint = int(model.parents[joint])
    return weights


def _chain_columns(arm: Arm, shape: ArmShape) -> dict[int, frozenset[int]]:
    """Per column of ``q``, the joints on the shape's chain that it drives."""
    model = arm.model
    out: dict[int, set[int]] = {}
    joint = shape.joint
    while joint > 0:
        out.setdefault(int(model.joints[joint].idx_q), set()).add(joint)
        joint = int(model.parents[joint])
    return {column: frozenset(joints) for column, joints in out.items()}


def pair_weights(
    arm: Arm, shapes: tuple[ArmShape, ...], weights: FloatArray, a: Any, b: Any
) -> FloatArray:
    """Sweep bounds of the self pairs ``(a[p], b[p])``, shape ``(P, n)``: ``W_p @ |dq|`` [m].

    ``weights`` (S, n) from :func:`motion_weights`. A column that drives the
    same joints on both shapes' chains (and no other joint of either) moves the
    pair rigidly, their distance unchanged, and is left out; every other column
    counts with both shapes' weights.
    """
    chains = [_chain_columns(arm, shape) for shape in shapes]
    result = weights[a] + weights[b]
    for p, (i, j) in enumerate(zip(np.asarray(a).tolist(), np.asarray(b).tolist(), strict=True)):
        for column, joints in chains[i].items():
            if chains[j].get(column) == joints:
                result[p, column] = 0.0
    out: FloatArray = result
    return out
