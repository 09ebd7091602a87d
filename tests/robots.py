"""Robot files of the example-robot-data package (a test dependency).

Read straight from the installed data package: its Python loader moved to the
separate example-robot-data-loaders, which the tests do not need.
"""

from __future__ import annotations

import importlib.metadata
import itertools
from pathlib import Path

import numpy as np
import pinocchio as pin

import cukekin


def robot_file(suffix: str) -> Path:
    """Path of the installed example-robot-data file ending in ``suffix``."""
    dist = importlib.metadata.distribution("example-robot-data")
    for file in dist.files or ():
        if str(file).endswith(suffix):
            return Path(str(file.locate()))
    raise FileNotFoundError(f"example-robot-data {dist.version} has no file ending in {suffix}")


def ur5_model() -> object:
    """The UR5 of example-robot-data as a pinocchio.Model (no meshes needed)."""
    return pin.buildModelFromUrdf(str(robot_file("ur_description/urdf/ur5_robot.urdf")))


UR5_URDF = "ur_description/urdf/ur5_robot.urdf"
PANDA_URDF = "panda_description/urdf/panda.urdf"
ROBOTS = {"ur5": (UR5_URDF, "tool0"), "panda": (PANDA_URDF, "panda_hand")}
"""Name -> (example-robot-data file, tool frame) of the robots the tests and benchmarks use."""


def robot_arm(name: str) -> cukekin.Arm:
    """A cukekin.Arm of one of :data:`ROBOTS` (read from example-robot-data's URDF)."""
    path, frame = ROBOTS[name]
    return cukekin.Arm.from_urdf(robot_file(path), tool_frame=frame)


def dense(waypoints: np.ndarray, step: float = 0.005) -> np.ndarray:
    """The path through ``waypoints`` sampled so that no joint moves more than ``step``."""
    parts = [
        np.linspace(a, b, max(2, int(np.ceil(np.abs(b - a).max() / step)) + 1))
        for a, b in itertools.pairwise(np.asarray(waypoints))
    ]
    return np.concatenate(parts)


def mimic_urdf() -> str:
    """Two revolute joints and a third that mimics the first (multiplier -2, offset 0.1)."""

    def link(name: str) -> str:
        return (
            f'<link name="{name}"><collision><origin xyz="0.15 0 0.02" rpy="0.3 0 0"/>'
            '<geometry><box size="0.3 0.05 0.05"/></geometry></collision></link>'
        )

    def joint(name: str, parent: str, child: str, extra: str = "") -> str:
        return (
            f'<joint name="{name}" type="revolute"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="0.3 0 0.1"/><axis xyz="0 1 1"/>'
            f'<limit lower="-1" upper="1" velocity="1" effort="1"/>{extra}</joint>'
        )

    return (
        '<robot name="m"><link name="base"/>'
        + link("a")
        + link("b")
        + link("c")
        + link("d")
        + '<joint name="j0" type="revolute"><parent link="base"/><child link="a"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>'
        + joint("j1", "a", "b")
        + joint("j2", "b", "c", '<mimic joint="j0" multiplier="-2" offset="0.1"/>')
        + joint("j3", "c", "d")
        + "</robot>"
    )


def prismatic_urdf() -> str:
    """A revolute joint, a prismatic one on an oblique axis mid-chain, a revolute joint on it,
    and a prismatic joint that mimics the first (multiplier 1.5, offset -0.05)."""
    box = '<geometry><box size="0.2 0.04 0.06"/></geometry>'
    limit = '<limit lower="{}" upper="{}" velocity="1" effort="1"/>'

    def link(name: str) -> str:
        return f'<link name="{name}"><collision><origin xyz="0.1 0.02 0"/>{box}</collision></link>'

    def joint(
        name: str, kind: str, parent: str, child: str, axis: str, lo: float, hi: float
    ) -> str:
        return (
            f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0.25 0.05 0.1" rpy="0.2 0.1 0"/><axis xyz="{axis}"/>'
            + limit.format(lo, hi)
            + ('<mimic joint="p1" multiplier="1.5" offset="-0.05"/>' if name == "p3" else "")
            + "</joint>"
        )

    return (
        '<robot name="p"><link name="base"/>'
        + "".join(link(n) for n in "abcd")
        + joint("r0", "revolute", "base", "a", "0 0 1", -2.0, 2.0)
        + joint("p1", "prismatic", "a", "b", "1 1 0.3", -0.2, 0.4)
        + joint("r2", "revolute", "b", "c", "1 0 0", -1.5, 1.5)
        + joint("p3", "prismatic", "c", "d", "0 1 1", -0.3, 0.3)
        + "</robot>"
    )


CUBE = 0.1  # [m] side of the test mesh


def cube_stl(path: Path) -> None:
    """An ASCII STL of a cube of side CUBE centred on its origin (12 triangles)."""
    h = CUBE / 2
    corners = np.array([[x, y, z] for x in (-h, h) for y in (-h, h) for z in (-h, h)])
    faces = [
        (0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
        (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3),
    ]  # fmt: skip
    lines = ["solid cube"]
    for a, b, c in faces:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += [f"vertex {p[0]} {p[1]} {p[2]}" for p in corners[[a, b, c]]]
        lines += ["endloop", "endfacet"]
    path.write_text("\n".join([*lines, "endsolid cube", ""]))
