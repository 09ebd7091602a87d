"""A one-joint arm whose only shape is a closed mesh tube, written as an STL (shared test code).

The tube lies 0.3 m along the arm's x axis, 6 cm wide; the joint turns it about z, so a
sweep of the joint passes its side and its end past whatever the scene puts about it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import cukekin as ck


def ringed_tube(sides: int, rings: int) -> tuple[np.ndarray, np.ndarray]:
    """A closed tube 0.3 m along x, 6 cm wide, of `rings` rings of `sides` corners."""
    angle = 2 * np.pi * np.arange(sides) / sides
    x = np.linspace(0.0, 0.3, rings)
    ring = np.column_stack([0.03 * np.cos(angle), 0.03 * np.sin(angle)])
    vertices = np.concatenate(
        [np.column_stack([np.full(sides, v), ring]) for v in x]
        + [np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]])]
    )
    cap0, cap1 = rings * sides, rings * sides + 1
    triangles = []
    for r in range(rings - 1):
        for k in range(sides):
            a, b = r * sides + k, r * sides + (k + 1) % sides
            triangles += [(a, b, b + sides), (a, b + sides, a + sides)]
    for k in range(sides):
        a, b = k, (k + 1) % sides
        triangles += [(cap0, b, a), (cap1, (rings - 1) * sides + a, (rings - 1) * sides + b)]
    return vertices, np.array(triangles)


def tube_arm(folder: Path, scene: ck.Scene, sides: int = 24, rings: int = 6) -> ck.CollisionChecker:
    """A one-joint arm (turning about z) whose only shape is the tube, no gripper."""
    vertices, triangles = ringed_tube(sides, rings)
    lines = ["solid tube"]
    for a, b, c in triangles:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += [f"vertex {x:.17g} {y:.17g} {z:.17g}" for x, y, z in vertices[[a, b, c]]]
        lines += ["endloop", "endfacet"]
    (folder / "tube.stl").write_text("\n".join([*lines, "endsolid tube", ""]))
    urdf = """<robot name="tube_arm">
      <link name="base"/>
      <link name="arm"><collision><geometry><mesh filename="tube.stl"/></geometry></collision>
      </link>
      <link name="tool"/>
      <joint name="turn" type="revolute"><parent link="base"/><child link="arm"/>
        <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="tip" type="fixed"><parent link="arm"/><child link="tool"/></joint>
    </robot>"""
    arm = ck.Arm.from_urdf(urdf, "tool")
    return ck.CollisionChecker(arm, scene, end_effector=ck.EndEffector(()), package_dirs=[folder])
