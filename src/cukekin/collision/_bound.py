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
from .._typing import FloatArray, IntArray
from ..model import Arm
from ._geometry import ArmShape
from ._mimic import CoreModel

__all__ = ["motion_weights", "pair_weights"]


def _kind(shortname: str) -> str:
    """'revolute' (RX, RY, RZ, RevoluteUnaligned), 'prismatic' (PX, .., PrismaticUnaligned)."""
    name = shortname.removeprefix("JointModel")
    if name in ("RX", "RY", "RZ", "RevoluteUnaligned"):
        return "revolute"
    if name in ("PX", "PY", "PZ", "PrismaticUnaligned"):
        return "prismatic"
    return "other"


def _core_columns(core: CoreModel, arm: Arm) -> tuple[IntArray, FloatArray, FloatArray]:
    """Per core coordinate: the arm coordinate it follows, its factor and its offset."""
    nq = int(core.model.nq)
    if core.source is None:
        return np.arange(nq), np.ones(nq), np.zeros(nq)
    assert core.scale is not None and core.shift is not None
    return core.source, core.scale, core.shift


def motion_weights(arm: Arm, shapes: tuple[ArmShape, ...], core: CoreModel) -> FloatArray:
    """``W`` of shape ``(S, n)``: shape ``g`` moves at most ``W[g] @ |dq|`` [m] on a step ``dq``.

    The bound is taken on the core's model (``core``: the arm's, or its URDF without
    mimic), whose coordinate ``c`` is ``scale[c] * q[source[c]] + shift[c]``: a mimic
    joint moves ``|scale|`` times as far as its primary, and its column's weight goes
    to the primary's, times ``|scale|`` (a joint that follows another adds to it).

    Raises:
        InvalidArgumentError: the arm has a joint other than a 1-dof revolute
            or prismatic one on a shape's chain, or a prismatic joint without
            finite limits.
    """
    model = core.model
    source, scale, shift = _core_columns(core, arm)
    weights = np.zeros((len(shapes), arm.n))
    offsets = [
        float(np.linalg.norm(model.jointPlacements[j].translation)) for j in range(model.njoints)
    ]
    for g, shape in enumerate(shapes):
        reach = float(np.linalg.norm(shape.transform_shape_to_joint[:3, 3])) + shape.bounding_radius
        joint = int(core.joint_map[shape.joint])
        while joint > 0:
            info = model.joints[joint]
            kind = _kind(info.shortname())
            if kind == "other" or info.nq != 1:
                raise InvalidArgumentError(
                    "arm",
                    "revolute or prismatic joints (the path check bounds their sweep)",
                    f"joint {model.names[joint]!r} of type {info.shortname()}",
                )
            c = int(info.idx_q)
            column, factor = int(source[c]), abs(float(scale[c]))
            if kind == "revolute":
                weights[g, column] += factor * reach
            else:
                weights[g, column] += factor
                ends = scale[c] * np.array([arm.lower[column], arm.upper[column]]) + shift[c]
                travel = float(np.abs(ends).max())
                if not np.isfinite(travel):
                    raise InvalidArgumentError(
                        "arm", "prismatic joints with finite limits", repr(model.names[joint])
                    )
                reach += travel
            reach += offsets[joint]
            joint = int(model.parents[joint])
    return weights


def _chain_columns(core: CoreModel, arm: Arm, shape: ArmShape) -> dict[int, frozenset[int]]:
    """Per column of ``q``, the joints (of the core's model) on the shape's chain that it drives."""
    model = core.model
    source, _, _ = _core_columns(core, arm)
    out: dict[int, set[int]] = {}
    joint = int(core.joint_map[shape.joint])
    while joint > 0:
        out.setdefault(int(source[int(model.joints[joint].idx_q)]), set()).add(joint)
        joint = int(model.parents[joint])
    return {column: frozenset(joints) for column, joints in out.items()}


def pair_weights(
    arm: Arm,
    shapes: tuple[ArmShape, ...],
    weights: FloatArray,
    a: Any,
    b: Any,
    core: CoreModel,
) -> FloatArray:
    """Sweep bounds of the self pairs ``(a[p], b[p])``, shape ``(P, n)``: ``W_p @ |dq|`` [m].

    ``weights`` (S, n) from :func:`motion_weights`. A column that drives the
    same joints on both shapes' chains (and no other joint of either) moves the
    pair rigidly, their distance unchanged, and is left out; every other column
    counts with both shapes' weights.
    """
    chains = [_chain_columns(core, arm, shape) for shape in shapes]
    result = weights[a] + weights[b]
    for p, (i, j) in enumerate(zip(np.asarray(a).tolist(), np.asarray(b).tolist(), strict=True)):
        for column, joints in chains[i].items():
            if chains[j].get(column) == joints:
                result[p, column] = 0.0
    out: FloatArray = result
    return out
