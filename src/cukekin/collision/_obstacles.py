"""Obstacle records: one frozen, validated dataclass per shape, in the arm's base frame [m].

A viewer or a planner reads a scene through these records only: ``kind`` says
which shape it is, ``name`` is unique in its scene, and the remaining fields
are the shape's parameters in the base frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np

from .._errors import InvalidArgumentError, ShapeError, quantities, quantity
from .._typing import BoolArray, FloatArray, IntArray
from .._validate import (
    MAX_LENGTH,
    as_float,
    as_float_array,
    as_transform,
    describe,
    frozen,
    frozen_copy,
)
from ..model._units import check_length
from ._meshes import MAX_MESH_TRIANGLES

__all__ = [
    "MAX_MESH_SCALE",
    "MAX_SCENE_POINTS",
    "MIN_MESH_SCALE",
    "MIN_SIZE",
    "BoxObstacle",
    "CapsuleObstacle",
    "MeshObstacle",
    "Obstacle",
    "ObstacleKind",
    "PointsObstacle",
    "SphereObstacle",
]

ObstacleKind = Literal["capsule", "box", "sphere", "points", "mesh"]

MIN_SIZE = 1e-6
"""[m] Smallest radius, box side or capsule length accepted: one micrometre."""
MAX_SCENE_POINTS = 500_000
"""The most points a scene's clouds may hold together (a checker holds each as a ball)."""
MIN_MESH_SCALE = 1e-6
"""Smallest scale [m per file unit] of a mesh file: a file in micrometres."""
MAX_MESH_SCALE = 1e3
"""Largest scale [m per file unit] of a mesh file: a file in kilometres."""

_ROTATION_TOLERANCE = 1e-9  # on max|R R^T - I| of a box's rotation


def _point(value: object, name: str) -> tuple[float, float, float]:
    array = as_float_array(value, name, expected="3 coordinates [m]")
    if array.shape != (3,):
        raise ShapeError(name, "3 coordinates [m], shape (3,)", f"shape {array.shape}")
    if not (np.abs(array) <= MAX_LENGTH).all():
        raise InvalidArgumentError(name, f"coordinates within {MAX_LENGTH:g} m", repr(array))
    return (float(array[0]), float(array[1]), float(array[2]))


def _size(value: object, name: str) -> float:
    number = as_float(value, name, unit="m")
    if not MIN_SIZE <= number <= MAX_LENGTH:
        raise InvalidArgumentError(
            name, f"a size from {MIN_SIZE:g} to {MAX_LENGTH:g} m", repr(number)
        )
    return number


def _radius(value: object) -> float:
    """A radius [m]: a size, and at most 10 m (``MAX_LINK_LENGTH``: 20 is millimetres)."""
    return check_length(_size(value, "radius"), "radius")


def _name(value: object) -> str:
    if not isinstance(value, str) or not value or value != value.strip():
        raise InvalidArgumentError(
            "name", "a non-empty string without surrounding spaces", describe(value)
        )
    return value


def _rotation(value: object) -> tuple[float, ...]:
    if value is None:
        return (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    matrix = as_float_array(value, "rotation", expected="a 3x3 rotation matrix")
    if matrix.shape == (9,):  # the record's own row-major form
        matrix = matrix.reshape(3, 3)
    if matrix.shape != (3, 3):
        raise ShapeError("rotation", "a 3x3 rotation matrix", f"shape {matrix.shape}")
    if not (np.abs(matrix) <= 1.0 + _ROTATION_TOLERANCE).all():
        raise InvalidArgumentError("rotation", "a rotation (entries within [-1, 1])", repr(matrix))
    error = float(np.abs(matrix @ matrix.T - np.eye(3)).max())
    det = float(np.linalg.det(matrix))
    if not error <= _ROTATION_TOLERANCE or det <= 0.0:
        raise InvalidArgumentError(
            "rotation",
            f"a proper rotation (|R R^T - I| <= {_ROTATION_TOLERANCE:g}, det R > 0)",
            f"|R R^T - I| = {error:.1e}, det R = {det:.3g}",
        )
    return tuple(float(v) for v in matrix.reshape(-1))


@dataclass(frozen=True)
class CapsuleObstacle:
    """A capsule: the points within ``radius`` of the segment ``p0``-``p1``.

    Attributes:
        name: Unique name in its scene.
        p0: One end of the axis [m], base frame.
        p1: The other end [m], at least 1 um from ``p0``.
        radius: Radius [m] > 0.
    """

    kind: ClassVar[ObstacleKind] = "capsule"
    name: str
    p0: tuple[float, float, float]
    p1: tuple[float, float, float]
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", _name(self.name))
        p0, p1 = _point(self.p0, "p0"), _point(self.p1, "p1")
        length = float(np.linalg.norm(np.subtract(p1, p0)))
        if not length >= MIN_SIZE:
            raise InvalidArgumentError(
                "p1", f"a point at least {MIN_SIZE:g} m from p0 (a capsule's axis)", repr(p1)
            )
        object.__setattr__(self, "p0", p0)
        object.__setattr__(self, "p1", p1)
        object.__setattr__(self, "radius", _radius(self.radius))

    def summary(self) -> str:
        """The detail: for this small record, its one-line :func:`repr`."""
        return repr(self)

    @property
    def length(self) -> float:
        """Length of the axis [m] (the capsule is this plus two radii long)."""
        return float(np.linalg.norm(np.subtract(self.p1, self.p0)))


@dataclass(frozen=True)
class BoxObstacle:
    """A box of side lengths ``size`` centred at ``center``, turned by ``rotation``.

    Attributes:
        name: Unique name in its scene.
        center: Centre [m], base frame.
        size: Full side lengths along the box's own x, y, z axes [m] > 0.
        rotation: Box-to-base rotation, 9 values, row-major (identity: axis aligned).
    """

    kind: ClassVar[ObstacleKind] = "box"
    name: str
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    rotation: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", _name(self.name))
        object.__setattr__(self, "center", _point(self.center, "center"))
        size = as_float_array(self.size, "size", expected="3 side lengths [m]")
        if size.shape != (3,):
            raise ShapeError("size", "3 side lengths [m], shape (3,)", f"shape {size.shape}")
        sides = tuple(_size(v, "size") for v in size)
        object.__setattr__(self, "size", sides)
        object.__setattr__(self, "rotation", _rotation(self.rotation))

    def summary(self) -> str:
        """The detail: for this small record, its one-line :func:`repr`."""
        return repr(self)

    @property
    def rotation_matrix(self) -> FloatArray:
        """Box-to-base rotation, shape ``(3, 3)``."""
        matrix: FloatArray = np.array(self.rotation, dtype=np.float64).reshape(3, 3)
        return matrix


@dataclass(frozen=True)
class SphereObstacle:
    """A ball.

    Attributes:
        name: Unique name in its scene.
        center: Centre [m], base frame.
        radius: Radius [m] > 0.
    """

    kind: ClassVar[ObstacleKind] = "sphere"
    name: str
    center: tuple[float, float, float]
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", _name(self.name))
        object.__setattr__(self, "center", _point(self.center, "center"))
        object.__setattr__(self, "radius", _radius(self.radius))

    def summary(self) -> str:
        """The detail: for this small record, its one-line :func:`repr`."""
        return repr(self)


@dataclass(frozen=True, eq=False)
class PointsObstacle:
    """A point cloud (a depth camera's view of the plant): a ball of ``radius`` per point.

    Attributes:
        name: Unique name in its scene.
        points: Positions [m], base frame, shape ``(P, 3)`` (a read-only copy).
        radius: Radius [m] > 0 of the ball around each point (the sensor's
            resolution, or the thickness to keep away from).
    """

    kind: ClassVar[ObstacleKind] = "points"
    name: str
    points: FloatArray
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", _name(self.name))
        points = as_float_array(self.points, "points", expected="positions [m] of shape (P, 3)")
        if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] == 0:
            raise ShapeError("points", "positions [m] of shape (P, 3), P >= 1", f"{points.shape}")
        if points.shape[0] > MAX_SCENE_POINTS:
            raise InvalidArgumentError(
                "points",
                f"at most {MAX_SCENE_POINTS} points (MAX_SCENE_POINTS): thin the cloud "
                "(a voxel grid of the ball radius keeps what the checker needs)",
                f"{points.shape[0]} points",
            )
        if not (np.abs(points) <= MAX_LENGTH).all():
            raise InvalidArgumentError("points", f"coordinates within {MAX_LENGTH:g} m", "larger")
        object.__setattr__(self, "points", frozen_copy(points, np.float64))
        object.__setattr__(self, "radius", _radius(self.radius))

    def __repr__(self) -> str:
        """One line: name, count, radius and bounding box [m] (:meth:`summary`: the points)."""
        low, high = self.points.min(axis=0), self.points.max(axis=0)
        return (
            f"PointsObstacle({self.name!r}, {self.points.shape[0]} points, radius "
            f"{quantity(self.radius, 'm')}, within {quantities(low)} .. {quantities(high, 'm')})"
        )

    def summary(self) -> str:
        """The detail: :func:`repr`, then the first 5 points [m]."""
        rows = [f"  {quantities(p, 'm')}" for p in self.points[:5]]
        more = self.points.shape[0] - len(rows)
        return "\n".join([repr(self), *rows, *([f"  ... {more} more"] if more > 0 else [])])


def _scale(value: object) -> tuple[float, float, float]:
    array = as_float_array(value, "scale", expected="a factor > 0 or 3 of them (x, y, z)")
    if array.shape == ():
        array = np.repeat(array, 3)
    if array.shape != (3,):
        raise ShapeError("scale", "a factor or 3 of them, shape () or (3,)", f"{array.shape}")
    if not ((array >= MIN_MESH_SCALE) & (array <= MAX_MESH_SCALE)).all():
        raise InvalidArgumentError(
            "scale",
            f"factors [m per file unit] from {MIN_MESH_SCALE:g} (um) to {MAX_MESH_SCALE:g} (km)",
            repr(array),
        )
    return (float(array[0]), float(array[1]), float(array[2]))


def _vertices(value: object) -> FloatArray:
    vertices = as_float_array(value, "vertices", expected="positions [m] of shape (V, 3)")
    if vertices.ndim != 2 or vertices.shape[1] != 3 or vertices.shape[0] < 3:
        raise ShapeError("vertices", "positions [m] of shape (V, 3), V >= 3", f"{vertices.shape}")
    if not (np.abs(vertices) <= MAX_LENGTH).all():
        raise InvalidArgumentError("vertices", f"coordinates within {MAX_LENGTH:g} m", "larger")
    return frozen_copy(vertices, np.float64)


def _triangles(value: object, vertex_count: int) -> IntArray:
    try:
        triangles = np.asarray(value)
    except (TypeError, ValueError, OverflowError, RecursionError) as exc:  # ragged, say
        raise InvalidArgumentError("triangles", "integer vertex indices", describe(value)) from exc
    if triangles.dtype == object or not (
        np.issubdtype(triangles.dtype, np.integer) or triangles.size == 0
    ):
        raise InvalidArgumentError(
            "triangles", "integer vertex indices", f"dtype {triangles.dtype}"
        )
    if triangles.ndim != 2 or triangles.shape[1] != 3 or triangles.shape[0] == 0:
        raise ShapeError(
            "triangles", "vertex indices of shape (T, 3), T >= 1", f"{triangles.shape}"
        )
    if triangles.shape[0] > MAX_MESH_TRIANGLES:
        raise InvalidArgumentError(
            "triangles",
            f"at most {MAX_MESH_TRIANGLES} (MAX_MESH_TRIANGLES) triangles",
            f"{triangles.shape[0]}",
        )
    if triangles.min() < 0 or triangles.max() >= vertex_count:
        raise InvalidArgumentError(
            "triangles", f"indices from 0 to {vertex_count - 1} (of vertices)", "out of range"
        )
    return frozen(np.array(triangles, dtype=np.int64, copy=True))


def flat_triangles(vertices: FloatArray, triangles: IntArray) -> BoolArray:
    """Which triangles have no area in double: a side's cross product with another is 0.

    The checker leaves those out of the mesh (src/core/collision/shapes.hpp,
    ``kept_triangles``: coal's sphere-triangle test calls any sphere its traversal reaches
    colliding with one, metres away).

    Args:
        vertices: Vertices [m], shape ``(V, 3)``.
        triangles: Vertex indices, shape ``(T, 3)``, each below ``V``.

    Returns:
        Shape ``(T,)``: True for a triangle of zero area.
    """
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    flat = np.zeros(triangles.shape[0], dtype=bool)
    for p, q, r in ((a, b, c), (b, c, a), (c, a, b)):
        normal = np.cross(q - p, r - p)
        flat |= ~(np.einsum("ij,ij->i", normal, normal) > 0)
    return flat


@dataclass(frozen=True, eq=False)
class MeshObstacle:
    """A triangle mesh, placed in the base frame by ``pose``.

    The checker takes it as coal's BVH of its triangles, as Pinocchio checks a
    mesh (a surface: a shape wholly inside a closed mesh does not touch it).
    Build one from a file with :meth:`~cukekin.Scene.add_mesh` (assimp through
    checked opens: STL, OBJ, COLLADA) or from arrays with
    :meth:`~cukekin.Scene.add_mesh_arrays`.

    Attributes:
        name: Unique name in its scene.
        vertices: Vertices [m] in the mesh's frame, ``scale`` applied, shape
            ``(V, 3)`` (a read-only copy).
        triangles: Vertex indices, shape ``(T, 3)``, ``1 <= T <= 200 000``
            (a read-only copy).
        pose: Mesh-to-base transform, 16 values, row-major (identity: the
            mesh's frame is the base frame).
        path: The absolute path of the file it was read from; None for arrays.
        scale: The factors (x, y, z) that took the file's vertices to metres
            (``1e-3`` for a file in mm); (1, 1, 1) for arrays.
    """

    kind: ClassVar[ObstacleKind] = "mesh"
    name: str
    vertices: FloatArray
    triangles: IntArray
    pose: tuple[float, ...] = tuple(float(v) for v in np.eye(4).reshape(-1))
    path: str | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", _name(self.name))
        vertices = _vertices(self.vertices)
        object.__setattr__(self, "vertices", vertices)
        triangles = _triangles(self.triangles, vertices.shape[0])
        if flat_triangles(vertices, triangles).all():
            raise InvalidArgumentError(
                "vertices",
                "positions giving a triangle of positive area (triangles of zero area are "
                "left out: coal calls any sphere near one colliding)",
                f"all {triangles.shape[0]} triangles of zero area",
            )
        object.__setattr__(self, "triangles", triangles)
        pose = as_float_array(self.pose, "pose", expected="a 4x4 mesh-to-base transform")
        transform = as_transform(pose.reshape(4, 4) if pose.shape == (16,) else pose, "pose")
        if not (np.abs(transform[:3, 3]) <= MAX_LENGTH).all():
            raise InvalidArgumentError("pose", f"a translation within {MAX_LENGTH:g} m", "larger")
        object.__setattr__(self, "pose", tuple(float(v) for v in transform.reshape(-1)))
        if self.path is not None and not isinstance(self.path, str):
            raise InvalidArgumentError(
                "path", "the mesh file's path (str) or None", describe(self.path)
            )
        object.__setattr__(self, "scale", _scale(self.scale))
        if self.path is None and self.scale != (1.0, 1.0, 1.0):
            raise InvalidArgumentError(
                "scale",
                "(1, 1, 1) for a mesh from arrays (its vertices are in metres: scale them)",
                repr(self.scale),
            )

    def __repr__(self) -> str:
        """One line: name, counts, the file and where the mesh's origin is [m]."""
        source = f"from {self.path!r}" if self.path is not None else "from arrays"
        origin = self.transform_mesh_to_base[:3, 3]
        return (
            f"MeshObstacle({self.name!r}, {self.vertices.shape[0]} vertices, "
            f"{self.triangles.shape[0]} triangles, {source}, scale {quantities(self.scale)}, "
            f"origin at {quantities(origin, 'm')})"
        )

    def summary(self) -> str:
        """The detail: :func:`repr`, the bounding box in the base frame [m] and the pose."""
        placed = self.vertices_in_base
        rows = [
            f"  [{' '.join(f'{v:>10.6g}' for v in row)}]" for row in self.transform_mesh_to_base
        ]
        return "\n".join(
            [
                repr(self),
                f"  within {quantities(placed.min(axis=0))} .. "
                f"{quantities(placed.max(axis=0), 'm')}"
                " (base frame); mesh-to-base:",
                *rows,
            ]
        )

    @property
    def transform_mesh_to_base(self) -> FloatArray:
        """The mesh-to-base transform, shape ``(4, 4)``."""
        matrix: FloatArray = np.array(self.pose, dtype=np.float64).reshape(4, 4)
        return matrix

    @property
    def vertices_in_base(self) -> FloatArray:
        """The vertices [m] in the base frame, shape ``(V, 3)``."""
        transform = self.transform_mesh_to_base
        placed: FloatArray = self.vertices @ transform[:3, :3].T + transform[:3, 3]
        return placed


Obstacle = CapsuleObstacle | BoxObstacle | SphereObstacle | PointsObstacle | MeshObstacle
"""Any obstacle record."""
