"""A one-joint arm whose only shape is a given mesh, written as an ASCII STL, and points
that fill a primitive (shared test code: the sphere and leaf-ball tests).

The arm turns about x; the checker has no gripper, so its one shape is the mesh.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

import cukekin as ck

__all__ = ["mesh_checker", "primitive_points", "strip_tube"]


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


def primitive_points(kind: str, p: tuple[float, ...], rng: np.random.Generator) -> np.ndarray:
    """Points inside and on the boundary of a primitive (its extreme points among them)."""
    n = 4000
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    if kind == "sphere":
        return np.concatenate([direction * p[0], direction * p[0] * rng.uniform(size=(n, 1))])
    if kind == "box":
        half = 0.5 * np.array(p[:3])
        inner = rng.uniform(-half, half, (n, 3))
        surface = inner.copy()
        axis = rng.integers(0, 3, n)
        surface[np.arange(n), axis] = np.sign(rng.normal(size=n)) * half[axis]
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return np.concatenate([inner, surface, corners * half])
    radius, half_length = p[0], 0.5 * p[1]
    z = rng.uniform(-half_length, half_length, n)
    angle = rng.uniform(0, 2 * np.pi, n)
    rim = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), z])
    inner = rim * np.array([1, 1, 0]) * np.sqrt(rng.uniform(size=(n, 1))) + np.column_stack(
        [0 * z, 0 * z, z]
    )
    if kind == "cylinder":
        edges = rim.copy()
        edges[:, 2] = np.sign(rng.normal(size=n)) * half_length
        caps = inner.copy()
        caps[:, 2] = edges[:, 2]
        return np.concatenate([rim, inner, edges, caps])
    ends = np.sign(rng.normal(size=(n, 1))) * np.array([0.0, 0.0, half_length])
    return np.concatenate([rim, inner, ends + direction * radius, ends + 0.5 * direction * radius])
