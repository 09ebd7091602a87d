"""A one-joint arm whose only shape is a given mesh, written as an ASCII STL (shared test code).

The arm turns about x; the checker has no gripper, so its one shape is the mesh.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

import cukekin as ck

__all__ = ["mesh_checker", "strip_tube"]


def mesh_checker(
    tmp_path: Path,
    vertices: np.ndarray,
    triangles: np.ndarray,
    scene: ck.Scene | None = None,
    scale: str = "1 1 1",
    limit: float = 1.0,
) -> ck.CollisionChecker:
    """The mesh (vertices [m] (V, 3), triangles (T, 3) indices) on a joint of +-``limit``
    [rad] about x, scaled by the URDF's ``scale``, among ``scene`` (none: empty)."""
    lines = ["solid probe"]
    for a, b, c in triangles:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += [f"vertex {x:.17g} {y:.17g} {z:.17g}" for x, y, z in vertices[[a, b, c]]]
        lines += ["endloop", "endfacet"]
    (tmp_path / "probe.stl").write_text("\n".join([*lines, "endsolid probe", ""]))
    urdf = textwrap.dedent(
        f"""\
        <robot name="probe_arm">
          <link name="base"/>
          <link name="arm"><collision><geometry>
            <mesh filename="probe.stl" scale="{scale}"/></geometry></collision></link>
          <link name="tool"/>
          <joint name="turn" type="revolute"><parent link="base"/><child link="arm"/>
            <axis xyz="1 0 0"/><limit lower="{-limit}" upper="{limit}" effort="1" velocity="1"/>
          </joint>
          <joint name="tip" type="fixed"><parent link="arm"/><child link="tool"/></joint>
        </robot>
        """
    )
    arm = ck.Arm.from_urdf(urdf, "tool")
    return ck.CollisionChecker(
        arm, ck.Scene() if scene is None else scene, end_effector=ck.EndEffector(()),
        package_dirs=[tmp_path],
    )  # fmt: skip


def strip_tube(length: float, width: float, sides: int) -> tuple[np.ndarray, np.ndarray]:
    """A closed prism along x whose sides are each two triangles the whole length long."""
    angle = 2 * np.pi * np.arange(sides) / sides
    ring = 0.5 * width * np.column_stack([np.cos(angle), np.sin(angle)])
    vertices = np.concatenate(
        [np.column_stack([np.full(sides, x), ring]) for x in (0.0, length)]
        + [np.array([[0.0, 0.0, 0.0], [length, 0.0, 0.0]])]
    )
    triangles = []
    for k in range(sides):
        a, b = k, (k + 1) % sides
        triangles += [(a, b, sides + b), (a, sides + b, sides + a)]
        triangles += [(2 * sides, b, a), (2 * sides + 1, sides + a, sides + b)]
    return vertices, np.array(triangles)
