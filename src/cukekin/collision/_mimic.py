"""The collision core's copy of an arm whose URDF has ``<mimic>`` joints.

The core receives its model as Pinocchio's serialized text, and Pinocchio 4.1 loads the text
of a model with mimic joints back broken (its kinematics then crash). The core therefore gets
the same URDF parsed without mimic (every joint its own coordinate), and each configuration
of the arm is expanded into that model's coordinates: a mimic joint's value is
``multiplier * q[primary] + offset``, as the URDF says.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .._errors import CukekinError, InvalidArgumentError
from .._typing import FloatArray, IntArray
from ..model import Arm
from ..model._pinocchio import on_big_stack

__all__ = ["CoreModel", "core_model"]


@dataclass(frozen=True)
class CoreModel:
    """The model the core checks on, and how an arm configuration maps onto it.

    Attributes:
        model: The ``pinocchio.Model`` handed to the core (no mimic joints).
        joint_map: The core model's joint index of each of the arm model's joints.
        source: For each core coordinate, the arm coordinate it reads; None: the same.
        scale: Multipliers of those coordinates (1 except for mimic joints).
        shift: Offsets of those coordinates (0 except for mimic joints).
    """

    model: Any
    joint_map: IntArray
    source: IntArray | None = None
    scale: FloatArray | None = None
    shift: FloatArray | None = None

    def expand(self, q: FloatArray) -> FloatArray:
        """Configurations ``(B, arm.n)`` as the core model's ``(B, nq)`` (contiguous)."""
        if self.source is None:
            return q
        assert self.scale is not None and self.shift is not None
        return np.ascontiguousarray(q[:, self.source] * self.scale + self.shift)


def _is_mimic(joint: Any) -> bool:
    return "Mimic" in joint.shortname()


def core_model(arm: Arm) -> CoreModel:
    """The core's model of ``arm``: its own, or its URDF without mimic (see the module).

    Raises:
        InvalidArgumentError: the arm has mimic joints but no URDF text (an
            :meth:`Arm.from_model` arm), so no mimic-free copy can be built.
    """
    model = arm.model
    mimic = [j for j in range(model.njoints) if _is_mimic(model.joints[j])]
    if not mimic:
        return CoreModel(model, np.arange(model.njoints))
    try:
        urdf: str | None = arm.urdf
    except CukekinError:  # an Arm.from_model arm: no URDF text
        urdf = None
    if urdf is None:
        names = [model.names[j] for j in mimic]
        raise InvalidArgumentError(
            "arm", "an arm without mimic joints, or one built by Arm.from_urdf", f"mimic {names}"
        )
    # mimic=False: every joint its own coordinate (on a big stack: Pinocchio's parser recurses)
    free = on_big_stack(lambda: pin.buildModelFromXML(urdf))
    rules = {
        joint.get("name"): joint.find("mimic")
        for joint in ET.fromstring(urdf).iter("joint")
        if joint.find("mimic") is not None
    }
    source = np.zeros(free.nq, dtype=np.int64)
    scale = np.ones(free.nq)
    shift = np.zeros(free.nq)
    joint_map = np.zeros(model.njoints, dtype=np.int64)
    for j in range(1, model.njoints):
        joint_map[j] = free.getJointId(model.names[j])
    for j in range(1, free.njoints):
        name, target = free.names[j], free.joints[j]
        lo, count = int(target.idx_q), int(target.nq)
        ours = model.joints[model.getJointId(name)]
        rule = rules.get(name)
        if _is_mimic(ours) and rule is not None:
            primary = model.joints[model.getJointId(rule.get("joint"))]
            source[lo] = int(primary.idx_q)
            scale[lo] = float(rule.get("multiplier", "1"))
            shift[lo] = float(rule.get("offset", "0"))
        else:
            source[lo : lo + count] = np.arange(int(ours.idx_q), int(ours.idx_q) + count)
    return CoreModel(free, joint_map, source, scale, shift)
