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

How each joint reads ``q`` comes from the arm's compiled Robot (``joint_reads``):
a mimic joint reads its primary's coordinate, times its multiplier, plus its
offset, and moves as the joint type it copies.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import FloatArray
from ..model import Arm
from ._geometry import ArmShape

__all__ = ["JointReads", "motion_weights", "pair_weights"]

JointReads = list[tuple[str, int, int, float, float]]
"""Per joint of the arm's model (the universe first), as the compiled Robot's
``joint_reads()`` gives them: the shortname of the joint's motion (a mimic
joint's: that of the joint it copies), its first ``q`` entry, how many entries it
reads, and the factor and offset of that read."""


def _kind(shortname: str) -> str:
    """'revolute' (RX, RY, RZ, RevoluteUnaligned), 'prismatic' (PX, .., PrismaticUnaligned)."""
    name = shortname.removeprefix("JointModel")
    if name in ("RX", "RY", "RZ", "RevoluteUnaligned"):
        return "revolute"
    if name in ("PX", "PY", "PZ", "PrismaticUnaligned"):
        return "prismatic"
    return "other"


def motion_weights(arm: Arm, shapes: tuple[ArmShape, ...], reads: JointReads) -> FloatArray:
    """``W`` of shape ``(S, n)``: shape ``g`` moves at most ``W[g] @ |dq|`` [m] on a step ``dq``.

    ``reads``: how each joint reads ``q`` (:data:`JointReads`). A mimic joint's value
    is ``scaling * q[c] + offset`` of its primary's coordinate ``c``: it moves
    ``|scaling|`` times as far as its primary, and its weight goes to the primary's
    column, times ``|scaling|`` (a joint that follows another adds to it).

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
        joint = int(shape.joint)
        while joint > 0:
            motion, column, count, scaling, offset = reads[joint]
            kind = _kind(motion)
            if kind == "other" or count != 1:
                raise InvalidArgumentError(
                    "arm",
                    "revolute or prismatic joints (the path check bounds their sweep)",
                    f"joint {model.names[joint]!r} of type {motion}",
                )
            factor = abs(scaling)
            if kind == "revolute":
                weights[g, column] += factor * reach
            else:
                weights[g, column] += factor
                ends = scaling * np.array([arm.lower[column], arm.upper[column]]) + offset
                travel = float(np.abs(ends).max())
                if not np.isfinite(travel):
                    raise InvalidArgumentError(
                        "arm", "prismatic joints with finite limits", repr(model.names[joint])
                    )
                reach += travel
            reach += offsets[joint]
            joint = int(model.parents[joint])
    return weights


def _chain_columns(arm: Arm, shape: ArmShape, reads: JointReads) -> dict[int, frozenset[int]]:
    """Per column of ``q``, the joints on the shape's chain that it drives."""
    model = arm.model
    out: dict[int, set[int]] = {}
    joint = int(shape.joint)
    while joint > 0:
        out.setdefault(reads[joint][1], set()).add(joint)
        joint = int(model.parents[joint])
    return {column: frozenset(joints) for column, joints in out.items()}


def pair_weights(
    arm: Arm,
    shapes: tuple[ArmShape, ...],
    weights: FloatArray,
    a: Any,
    b: Any,
    reads: JointReads,
) -> FloatArray:
    """Sweep bounds of the self pairs ``(a[p], b[p])``, shape ``(P, n)``: ``W_p @ |dq|`` [m].

    ``weights`` (S, n) from :func:`motion_weights`. A column that drives the
    same joints on both shapes' chains (and no other joint of either) moves the
    pair rigidly, their distance unchanged, and is left out; every other column
    counts with both shapes' weights.
    """
    chains = [_chain_columns(arm, shape, reads) for shape in shapes]
    result = weights[a] + weights[b]
    for p, (i, j) in enumerate(zip(np.asarray(a).tolist(), np.asarray(b).tolist(), strict=True)):
        for column, joints in chains[i].items():
            if chains[j].get(column) == joints:
                result[p, column] = 0.0
    out: FloatArray = result
    return out
