"""Triangle meshes of the simple shapes: cylinders, capsules, spheres and boxes, centred at 0."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._typing import FloatArray, IntArray

__all__ = ["box_mesh", "capsule_mesh", "cylinder_mesh", "sphere_mesh"]


def cylinder_mesh(radius: float, length: float, segments: int = 32) -> tuple[FloatArray, IntArray]:
    """A closed cylinder along z, centred at the origin.

    Args:
        radius: Its radius [m].
        length: Its length along z [m].
        segments: Facets around the axis.

    Returns:
        Vertices ``(V, 3)`` [m] and triangles ``(F, 3)``.
    """
    angles = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    ring = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
    half = length / 2.0
    bottom = np.column_stack([ring, np.full(segments, -half)])
    top = np.column_stack([ring, np.full(segments, half)])
    vertices = np.vstack([bottom, top, [[0.0, 0.0, -half], [0.0, 0.0, half]]])
    k = np.arange(segments)
    nxt = (k + 1) % segments
    c0, c1 = 2 * segments, 2 * segments + 1
    faces = np.vstack(
        [
            np.column_stack([k, nxt, k + segments]),
            np.column_stack([nxt, nxt + segments, k + segments]),
            np.column_stack([np.full(segments, c0), nxt, k]),
            np.column_stack([np.full(segments, c1), k + segments, nxt + segments]),
        ]
    )
    return vertices, faces.astype(np.int64)


def sphere_mesh(radius: float, rings: int = 12, segments: int = 24) -> tuple[FloatArray, IntArray]:
    """A UV sphere centred at the origin.

    Args:
        radius: Its radius [m].
        rings: Bands from pole to pole.
        segments: Facets around the z axis.

    Returns:
        Vertices ``(V, 3)`` [m] and triangles ``(F, 3)``.
    """
    return capsule_mesh(radius, 0.0, rings, segments)


def capsule_mesh(
    radius: float, length: float, rings: int = 12, segments: int = 24
) -> tuple[FloatArray, IntArray]:
    """A capsule along z, centred at the origin: two hemispheres ``length`` apart.

    Args:
        radius: Its radius [m].
        length: Distance between the hemispheres' centres [m] (0: a sphere).
        rings: Bands from pole to pole (even).
        segments: Facets around the z axis.

    Returns:
        Vertices ``(V, 3)`` [m] and triangles ``(F, 3)``.
    """
    polar = np.linspace(0.0, np.pi, rings + 1)
    azimuth = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    sin_p, cos_p = np.sin(polar)[:, None], np.cos(polar)[:, None]
    x = radius * sin_p * np.cos(azimuth)[None, :]
    y = radius * sin_p * np.sin(azimuth)[None, :]
    z = radius * cos_p + np.where(cos_p >= 0.0, length / 2.0, -length / 2.0)
    z = np.broadcast_to(z, x.shape)
    vertices = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    faces = []
    for i in range(rings):
        for j in range(segments):
            a = i * segments + j
            b = i * segments + (j + 1) % segments
            c, d = a + segments, b + segments
            faces.append((a, c, b))
            faces.append((b, c, d))
    return vertices, np.array(faces, dtype=np.int64)


def box_mesh(size: Any) -> tuple[FloatArray, IntArray]:
    """A box of edge lengths ``size`` [m], centred at the origin.

    Args:
        size: Edge lengths along x, y, z [m].

    Returns:
        Vertices ``(8, 3)`` [m] and triangles ``(12, 3)``.
    """
    half = np.asarray(size, dtype=np.float64) / 2.0
    corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    faces = [
        (0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5),  # x = -, x = +
        (0, 4, 5), (0, 5, 1), (2, 3, 7), (2, 7, 6),  # y = -, y = +
        (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3),  # z = -, z = +
    ]  # fmt: skip
    return corners * half, np.array(faces, dtype=np.int64)
