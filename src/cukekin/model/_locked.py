"""An arm with some joints locked: held at given values, removed from ``q``.

Pinocchio's ``buildReducedModel`` turns each locked joint into a fixed one whose
placement is the joint's placement times its motion at the held value, and moves
the geometry and frames onto the joint left above it. The same reduction is done
here on the arm's URDF text (a locked joint becomes ``type="fixed"`` with that
placement as its ``<origin>``), so that everything which reads the URDF (the
collision geometry and its meshes, the viewer's visuals, pickling, a rail mount)
follows with no second path; the tests check the poses against
``buildReducedModel``. An arm built from a bare ``pinocchio.Model`` (no URDF)
is reduced by ``buildReducedModel`` itself. A ``<mimic>`` joint whose primary is
locked is held at ``multiplier * value + offset``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np
import pinocchio as pin

from .._errors import CukekinError, InvalidArgumentError, JointLimitError, NonFiniteError
from .._typing import FloatArray, RealLike
from .._validate import describe, frozen
from ._arm import TOOL_Z_COLUMN, Arm, subclass_state

__all__ = ["LOCKABLE_TYPES", "LockedArm", "held_values", "locked_urdf"]

_MOVING_TAGS = ("origin", "axis", "limit", "mimic", "dynamics", "safety_controller", "calibration")
"""A locked joint's elements that describe its motion: replaced by one fixed ``<origin>``."""

LOCKABLE_TYPES = ("revolute", "continuous", "prismatic")
"""URDF joint types that can be locked (one value each: an angle [rad] or a length [m])."""


def _vector(text: str | None, default: tuple[float, float, float]) -> FloatArray:
    if text is None:
        return np.array(default)
    return np.array([float(v) for v in text.split()], dtype=np.float64)


def _origin(joint: ET.Element) -> FloatArray:
    """The joint's ``<origin>`` as ``transform_child_to_parent``, ``(4, 4)``."""
    element = joint.find("origin")
    out = np.eye(4)
    if element is not None:
        out[:3, :3] = pin.rpy.rpyToMatrix(_vector(element.get("rpy"), (0.0, 0.0, 0.0)))
        out[:3, 3] = _vector(element.get("xyz"), (0.0, 0.0, 0.0))
    return out


def _motion(kind: str, axis: FloatArray, value: float) -> FloatArray:
    """The joint's own motion at ``value``: a rotation about ``axis`` or a shift along it."""
    out = np.eye(4)
    if kind == "prismatic":
        out[:3, 3] = value * axis
    else:
        out[:3, :3] = pin.exp3(value * axis)
    return out


def _text(values: FloatArray) -> str:
    return " ".join(repr(float(v)) for v in values)


def _mimic_values(joints: dict[str, ET.Element], held: dict[str, float]) -> dict[str, float]:
    """``held`` and every mimic joint whose primary is held, at its mimic value."""
    out = dict(held)
    grew = True
    while grew:  # a mimic of a mimic follows too
        grew = False
        for name, joint in joints.items():
            rule = joint.find("mimic")
            if name in out or rule is None or rule.get("joint") not in out:
                continue
            multiplier = float(rule.get("multiplier", "1"))
            offset = float(rule.get("offset", "0"))
            out[name] = multiplier * out[str(rule.get("joint"))] + offset
            grew = True
    return out


def _joints(root: ET.Element) -> dict[str, ET.Element]:
    """The URDF's ``<joint>`` elements by name: the robot's children only.

    A ``<transmission>`` names its joints in ``<joint>`` elements of its own,
    which are no joints (Pinocchio reads the robot's children only).
    """
    return {str(j.get("name")): j for j in root.findall("joint")}


def held_values(urdf: str, values: Mapping[str, float]) -> dict[str, float]:
    """``values`` and the value of every ``<mimic>`` joint that follows one of them.

    Args:
        urdf: URDF text.
        values: Joint name -> held value [rad or m].

    Returns:
        Joint name -> held value, the mimic joints (of mimic joints, too) added.
    """
    return _mimic_values(_joints(ET.fromstring(urdf)), dict(values))


def locked_urdf(urdf: str, values: Mapping[str, float], *, keep_mimic: bool = True) -> str:
    """The URDF with the joints of ``values`` (and their mimic joints) fixed at those values.

    Args:
        urdf: URDF text whose joint axes have unit length (an arm's :attr:`Arm.urdf`).
        values: Joint name -> held value [rad or m], already checked.
        keep_mimic: False for an arm loaded without mimic (Pinocchio refused it):
            the ``<mimic>`` of the joints left is dropped too, so that they stay
            free coordinates as in that arm (with the refused one fixed,
            Pinocchio could accept the others and take them out of ``q``).

    Returns:
        The URDF text: each held joint ``type="fixed"``, its ``<origin>`` its
        placement times its motion at the value, its axis, limits and mimic gone.
    """
    root = ET.fromstring(urdf)
    joints = _joints(root)
    for name, value in _mimic_values(joints, dict(values)).items():
        joint = joints[name]
        kind = joint.get("type", "")
        if kind not in LOCKABLE_TYPES:
            continue  # a mimic rule on a fixed joint: nothing moves
        element = joint.find("axis")
        axis = _vector(None if element is None else element.get("xyz"), (1.0, 0.0, 0.0))
        if kind != "prismatic":
            # the same rotation in (-pi, pi]: value * axis of a huge angle (1e200 on a
            # continuous joint) overflows exp3's norm into a NaN origin. sin and cos reduce
            # exactly, as parent_q's (cos, sin) do.
            value = math.atan2(math.sin(value), math.cos(value))
        placement = _origin(joint) @ _motion(kind, axis, value)
        moving = (
            "origin",
            "axis",
            "limit",
            "mimic",
            "dynamics",
            "safety_controller",
            "calibration",
        )
        for tag in moving:
            for element in joint.findall(tag):
                joint.remove(element)
        joint.set("type", "fixed")
        rpy = pin.rpy.matrixToRpy(placement[:3, :3])
        origin = ET.Element("origin", xyz=_text(placement[:3, 3]), rpy=_text(rpy))
        joint.insert(0, origin)
    if not keep_mimic:
        for joint in joints.values():
            for element in joint.findall("mimic"):
                joint.remove(element)
    return ET.tostring(root, encoding="unicode")


def _check_values(arm: Arm, joints: Any) -> dict[str, float]:
    """``joints`` as ``{name: value}``, every name a lockable joint of ``arm`` and in its limits."""
    if not isinstance(joints, Mapping):
        raise InvalidArgumentError(
            "joints", "a mapping of joint names to values [rad or m]", describe(joints)
        )
    if not joints:
        raise InvalidArgumentError("joints", "at least one joint to lock", "an empty mapping")
    model = arm.model
    names = arm.joint_names
    out: dict[str, float] = {}
    for name, value in joints.items():
        if not isinstance(name, str) or name not in names or not model.existJointName(name):
            raise InvalidArgumentError(
                "joints",
                f"names of the arm's moving joints (one of {list(names)}; a mimic joint "
                "follows its primary: lock the primary)",
                repr(name),
            )
        joint = model.joints[model.getJointId(name)]
        kind = joint.shortname()
        if int(joint.nv) != 1 or "Mimic" in kind:
            raise InvalidArgumentError(
                "joints", "revolute, continuous or prismatic joints", f"{name!r} ({kind})"
            )
        if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "fiu":
            value = value[()]  # a 0-d array of a real number
        if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (int, float, np.integer, np.floating)
        ):
            raise InvalidArgumentError(
                "joints", f"a number [rad or m] for joint {name!r}", describe(value)
            )
        try:
            number = float(value)
        except OverflowError:  # an int past float's range: no joint reaches it
            raise InvalidArgumentError(
                "joints", f"a number [rad or m] for joint {name!r} in float range", describe(value)
            ) from None
        if not math.isfinite(number):
            raise NonFiniteError("joints", f"a finite value for joint {name!r}", repr(number))
        k = int(joint.idx_q)
        if int(joint.nq) == 1:  # a continuous joint (cos, sin) has no limits
            lower, upper = float(arm.lower[k]), float(arm.upper[k])
            if not lower <= number <= upper:
                raise JointLimitError(name, number, lower, upper, argument="joints")
        out[name] = number
    if len(out) == len(names):
        raise InvalidArgumentError(
            "joints", "at least one joint left moving", f"every joint locked ({sorted(out)})"
        )
    return out


def _check_followers(arm: Arm, values: dict[str, float], followed: dict[str, float]) -> None:
    """The mimic joints held with ``values`` that ``arm`` has as free coordinates, checked.

    A parent loaded without mimic (Pinocchio refused it) has them in its ``q``:
    held at ``multiplier * value + offset``, they must be inside its limits,
    and some joint must still move.
    """
    for name, value in followed.items():
        if not math.isfinite(value):  # multiplier * value + offset past float's range
            raise NonFiniteError(
                "joints", f"a held value of mimic joint {name!r} in float range", repr(value)
            )
    names = arm.joint_names
    if all(name in followed for name in names):
        raise InvalidArgumentError(
            "joints",
            "at least one joint left moving",
            f"every joint locked ({sorted(values)} and the mimic joints that follow them)",
        )
    spans = _spans(arm)
    for name, value in followed.items():
        if name in values or name not in spans or spans[name][1] != 1:
            continue
        k = spans[name][0]
        lower, upper = float(arm.lower[k]), float(arm.upper[k])
        if not lower <= value <= upper:
            raise JointLimitError(name, value, lower, upper, argument="joints")


def _mimic_free(arm: Arm, urdf: str) -> bool:
    """Whether ``arm`` was loaded without mimic: a ``<mimic>`` joint is a coordinate of its q."""
    names = set(arm.joint_names)
    joints = _joints(ET.fromstring(urdf))
    return any(j.find("mimic") is not None for n, j in joints.items() if n in names)


def _spans(arm: Arm) -> dict[str, tuple[int, int, int]]:
    """Joint name -> (first q index, nq, v index) in ``arm``'s model."""
    model = arm.model
    return {
        str(model.names[j]): (
            int(model.joints[j].idx_q),
            int(model.joints[j].nq),
            int(model.joints[j].idx_v),
        )
        for j in range(1, model.njoints)
        if "Mimic" not in model.joints[j].shortname()
    }


def _reduced_model(arm: Arm, values: Mapping[str, float]) -> Any:
    """``buildReducedModel`` of a model without URDF text (and so without mimic joints)."""
    model = arm.model
    q = pin.neutral(model)
    ids = []
    for name, value in values.items():
        j = model.getJointId(name)
        joint = model.joints[j]
        if int(joint.nq) == 2:
            q[joint.idx_q : joint.idx_q + 2] = (math.cos(value), math.sin(value))
        else:
            q[joint.idx_q] = value
        ids.append(j)
    return pin.buildReducedModel(model, sorted(ids), q)


class LockedArm(Arm):
    """An arm with some joints held at fixed values: ``LockedArm(arm, joints)`` or ``arm.locked``.

    Its ``q`` is the parent's without the locked joints (and without the
    mimic joints that follow them); its limits are the parent's for the
    joints left. It keeps the parent's tool frame, approach column and
    default end-effector rule (a locked :class:`~cukekin.CucumberArm` still
    gets the paper's gripper in a collision checker), but its FK, Jacobian
    and IK are the generic arm's (the numerical IK, no closed form).
    :meth:`Arm.locked` documents the reduction.

    Args:
        arm: The arm whose joints are held (its :attr:`parent`).
        joints: Joint name -> held value [rad, or m for a prismatic joint].

    Raises:
        InvalidArgumentError: ``arm`` is not an Arm, or ``joints`` is not a
            mapping, is empty, names a joint that is not a moving joint of the
            arm (a mimic joint: lock its primary), a joint with more than one
            coordinate, a value that is not a number, or every joint.
        NonFiniteError: a value is NaN or infinite.
        JointLimitError: a value is outside its joint's limits (on an arm
            loaded without mimic, also a mimic joint's held value).
    """

    _LIBRARY_STATE: ClassVar[frozenset[str]] = Arm._LIBRARY_STATE | {
        "_approach",
        "_free_q",
        "_gripper",
        "_held",
        "_held_q",
        "_parent",
    }
    _parent: Arm
    _held: Mapping[str, float]
    _free_q: Any
    _approach: int
    _gripper: bool

    def __init__(self, arm: Arm, joints: Mapping[str, RealLike]) -> None:
        if not isinstance(arm, Arm):
            raise InvalidArgumentError("arm", "an Arm", describe(arm))
        values = _check_values(arm, joints)
        urdf = arm.urdf if arm.has_urdf else None
        if urdf is not None:
            followed = held_values(urdf, values)
            _check_followers(arm, values, followed)
            keep = not _mimic_free(arm, urdf)
            text = locked_urdf(urdf, values, keep_mimic=keep)
            built = Arm.from_urdf(text, tool_frame=arm.tool_frame)
        else:
            built = Arm.from_model(_reduced_model(arm, values), arm.tool_frame)
            followed = dict(values)
        self.__dict__.update(built.__dict__)
        self._adopt(arm, values, followed)

    @classmethod
    def from_urdf(cls, *_: Any, **__: Any) -> LockedArm:
        """Refused: lock the joints of an :class:`Arm` (:meth:`Arm.locked`).

        Raises:
            CukekinError: always.
        """
        raise CukekinError("a LockedArm is made by LockedArm(arm, joints), not from a URDF")

    @classmethod
    def from_model(cls, *_: Any, **__: Any) -> LockedArm:
        """Refused: lock the joints of an :class:`Arm` (:meth:`Arm.locked`).

        Raises:
            CukekinError: always.
        """
        raise CukekinError("a LockedArm is made by LockedArm(arm, joints), not from a model")

    @classmethod
    def from_dh_json(cls, *_: Any, **__: Any) -> LockedArm:
        """Refused: lock the joints of an :class:`Arm` (:meth:`Arm.locked`).

        Raises:
            CukekinError: always.
        """
        raise CukekinError("a LockedArm is made by LockedArm(arm, joints), not from a table")

    def _adopt(self, parent: Arm, values: dict[str, float], followed: dict[str, float]) -> None:
        self._parent = parent
        self._held = MappingProxyType(dict(values))
        self._gripper = parent.paper_gripper
        # Deprecated on Arm (2), a subclass's own (the cucumber arm's 0) read: no
        # warnings.catch_warnings, which changes every thread's filters while it runs (two
        # threads locking at once could leave DeprecationWarning ignored for good).
        own = type(parent).approach_column is not Arm.approach_column
        self._approach = parent.approach_column if own else TOOL_Z_COLUMN
        ours, theirs = _spans(self), _spans(parent)
        q_index = np.zeros(self.n, dtype=np.int64)
        v_index = np.zeros(self.nv, dtype=np.int64)
        for name, (k, count, v) in ours.items():
            pk, _, pv = theirs[name]
            q_index[k : k + count] = np.arange(pk, pk + count)
            v_index[v] = pv
        self._free_q = frozen(q_index)
        self._lower = frozen(np.array(parent.lower[q_index]))
        self._upper = frozen(np.array(parent.upper[q_index]))
        self._velocity = frozen(np.array(parent.velocity_limit[v_index]))
        self._acceleration = frozen(np.array(parent.acceleration_limit[v_index]))
        # followed: the held joints and their mimic joints, which a parent loaded without
        # mimic (Pinocchio refused it) has as free coordinates of its own q.
        self._names = tuple(name for name in parent.joint_names if name not in followed)
        if set(self._names) != set(ours):  # the reduced URDF moves other joints than meant
            raise CukekinError(
                f"locking {sorted(values)} left the joints {sorted(ours)} moving, not "
                f"{list(self._names)} (a URDF this reduction does not understand)"
            )
        held_q = pin.neutral(parent.model)
        for name, value in followed.items():
            if name not in theirs:
                continue  # a mimic joint of the parent's model: it follows by itself
            k, count, _ = theirs[name]
            held_q[k : k + count] = (math.cos(value), math.sin(value)) if count == 2 else value
        self._held_q = frozen(held_q)

    @property
    def parent(self) -> Arm:
        """The arm whose joints were locked."""
        return self._parent

    @property
    def locked_joints(self) -> Mapping[str, float]:
        """Joint name -> held value [rad or m] (read-only; mimic joints that follow not listed)."""
        return self._held

    @property
    def paper_gripper(self) -> bool:
        """The parent's :attr:`Arm.paper_gripper`."""
        return self._gripper

    @property
    def approach_column(self) -> int:
        """The parent's :attr:`Arm.approach_column`."""
        return self._approach

    def parent_q(self, q: Any) -> FloatArray:
        """The parent arm's configurations of this arm's ``q`` (the locked joints filled in).

        Args:
            q: Joint values of this arm, shape ``(n,)`` or ``(..., n)``.

        Returns:
            Joint values of :attr:`parent`, shape ``(parent.n,)`` or ``(..., parent.n)``.
        """
        values = self._q(q)
        out = np.broadcast_to(self._held_q, (*values.shape[:-1], self._held_q.shape[0])).copy()
        out[..., self._free_q] = values
        result: FloatArray = out
        return result

    def _summary_head(self) -> str:
        held = ", ".join(f"{name}={value:g}" for name, value in self._held.items())
        return f"{self!r}: {self.n} joints of {self._parent!r} with {held} locked"

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle as the parent and the held values (the parent pickles as itself).

        A subclass's instance rebuilds as that subclass (its ``__init__`` is not
        called), with its own attributes (those the library does not set).
        """
        cls = type(self)
        if cls is LockedArm:
            return (LockedArm, (self._parent, dict(self._held)))
        return (_locked_as, (self._parent, dict(self._held), cls), subclass_state(self))


def _locked_as(parent: Arm, held: dict[str, float], cls: type[LockedArm]) -> LockedArm:
    """A pickled subclass instance of :class:`LockedArm`: ``parent`` with ``held`` locked."""
    arm = cls.__new__(cls)
    LockedArm.__init__(arm, parent, held)
    return arm
