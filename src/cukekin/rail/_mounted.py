"""An arm on one straight piece of the rail: its URDF behind a prismatic joint.

The scene is in the greenhouse frame and the base moves with the vehicle. One
collision checker per straight segment serves every stop on it: the checker's
arm is the arm behind a prismatic joint ``rail`` along the segment (its
coordinate: the distance from the segment's start [m]), so a configuration
``(s - s_start, q)`` places the arm at any stop of the segment and the scene's
tree is built once.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._errors import CukekinError
from .._typing import FloatArray
from ..collision import CollisionChecker, EndEffector, Scene, default_end_effector
from ..model import Arm
from ._rail import Rail

__all__ = ["SegmentChecker", "segment_checkers"]

RAIL_JOINT = "rail"
_ROOT = "greenhouse"


@dataclass(frozen=True, eq=False)
class SegmentChecker:
    """The checker of the arm on one segment of the rail.

    Attributes:
        segment: The segment's index.
        s_start: Arc length at the segment's start [m].
        s_end: Arc length at its end [m].
        checker: A :class:`~cukekin.CollisionChecker` of the arm behind the
            prismatic joint, in the greenhouse frame.
    """

    segment: int
    s_start: float
    s_end: float
    checker: CollisionChecker

    def q(self, s: FloatArray, q: FloatArray) -> FloatArray:
        """Configurations ``(s - s_start, q)`` of the checker's arm, shape ``(B, 1 + n)``."""
        out = np.empty((q.shape[0], q.shape[1] + 1))
        out[:, 0] = s - self.s_start
        out[:, 1:] = q
        return out


def _root_link(urdf: ET.Element) -> str:
    children = {j.find("child").get("link") for j in urdf.iter("joint")}  # type: ignore[union-attr]
    roots = [link.get("name", "") for link in urdf.iter("link") if link.get("name") not in children]
    if len(roots) != 1:
        raise CukekinError(f"the arm's URDF has {len(roots)} root links: one is needed on a rail")
    return roots[0]


def _xyz(values: FloatArray) -> str:
    return " ".join(repr(float(v)) for v in values)


def mounted_urdf(arm: Arm, frame: FloatArray, axis: FloatArray, length: float) -> str:
    """The arm's URDF behind a prismatic joint ``rail`` placed at ``frame``, moving along ``axis``.

    Args:
        arm: The arm.
        frame: ``transform_base_to_greenhouse`` at the segment's start, ``(4, 4)``.
        axis: The travel direction in the base frame, a unit vector.
        length: The segment's length [m] (the joint's upper limit).
    """
    root = ET.fromstring(arm.urdf)
    base = _root_link(root)
    names = {link.get("name") for link in root.iter("link")} | {
        j.get("name") for j in root.iter("joint")
    }
    world, joint = _ROOT, RAIL_JOINT
    while world in names:
        world = "_" + world
    while joint in names:
        joint = "_" + joint
    ET.SubElement(root, "link", name=world)
    rail = ET.SubElement(root, "joint", name=joint, type="prismatic")
    rpy = pin.rpy.matrixToRpy(np.asarray(frame[:3, :3]))
    ET.SubElement(rail, "origin", xyz=_xyz(frame[:3, 3]), rpy=_xyz(rpy))
    ET.SubElement(rail, "parent", link=world)
    ET.SubElement(rail, "child", link=base)
    ET.SubElement(rail, "axis", xyz=_xyz(axis))
    ET.SubElement(rail, "limit", lower="-1e-6", upper=repr(length + 1e-6), effort="0", velocity="0")
    return ET.tostring(root, encoding="unicode")


def segment_checkers(
    arm: Arm,
    rail: Rail,
    scene: Scene,
    *,
    margin: float = 0.0,
    end_effector: EndEffector | None = None,
    package_dirs: Iterable[str | os.PathLike[str]] | None = None,
    segments: Iterable[int] | None = None,
) -> dict[int, SegmentChecker]:
    """One :class:`SegmentChecker` per segment of ``rail`` (or per one of ``segments``).

    Args:
        arm: The arm on the carriage.
        rail: The rail.
        scene: The obstacles in the greenhouse frame.
        margin: Clearance [m] the checks keep.
        end_effector: The gripper's shapes; None for
            :func:`~cukekin.default_end_effector` of ``arm``.
        package_dirs: Folders of the URDF's collision meshes (see
            :class:`~cukekin.CollisionChecker`).
        segments: The segments needed; None for all.

    Returns:
        ``{segment index: SegmentChecker}``.
    """
    starts = rail._starts
    effector = default_end_effector(arm) if end_effector is None else end_effector
    wanted = range(rail.points.shape[0] - 1) if segments is None else sorted(set(segments))
    out: dict[int, SegmentChecker] = {}
    for k in wanted:
        s0, s1 = float(starts[k]), float(starts[k + 1])
        frame = rail.base_to_greenhouse(max(min(s0, rail.s_max), rail.s_min))
        if not rail.s_min <= s0:  # the segment starts before s_min: extrapolate back along it
            carriage = rail.carriage_to_greenhouse(rail.s_min)
            frame = frame.copy()
            frame[:3, 3] -= (rail.s_min - s0) * carriage[:3, 0]
        carriage_x = rail.carriage_to_greenhouse(min(max(0.5 * (s0 + s1), rail.s_min), rail.s_max))
        axis = frame[:3, :3].T @ carriage_x[:3, 0]
        text = mounted_urdf(arm, frame, axis, s1 - s0)
        mounted = Arm.from_urdf(text, tool_frame=arm.tool_frame)
        checker = CollisionChecker(
            mounted, scene, margin=margin, end_effector=effector, package_dirs=package_dirs
        )
        out[k] = SegmentChecker(k, s0, s1, checker)
    return out
