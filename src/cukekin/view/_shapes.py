"""What the viewer draws of a scene: simple shape records, read from any obstacle by duck typing.

A scene is whatever holds obstacles: ``None``; one obstacle; a sequence of
them; or any object with an ``obstacles`` iterable (and, optionally, a
``targets`` array of points). An obstacle is recognised by its attributes
(or keys, for a ``dict`` such as a JSON record with a ``"type"``), first match
first:

=======================================  =========================================
attributes (or keys)                     drawn as
=======================================  =========================================
``vertices``, ``triangles`` [, ``pose``]  a triangle mesh, placed by a 4x4 ``pose``
``p0``, ``p1``, ``radius``             a capsule between two points
``points``, ``radius``                 a cloud of points of that radius
``center``, ``radius``                 a sphere
``center``, ``size`` [, ``rotation``]  a box of edge lengths ``size``, rotated
``lower``, ``upper``                   an axis-aligned box (:class:`~cukekin.KeepOutBox`)
``normal``, ``offset``                 a plane (:class:`~cukekin.KeepOutHalfSpace`)
=======================================  =========================================

Every value is in the base frame [m]. So the obstacles of a later
``cukekin.Scene`` (capsules, boxes, spheres, point clouds, meshes) draw without this
module knowing their class, as long as they carry these names.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import FloatArray, IntArray
from .._validate import MAX_LENGTH, as_float, as_float_array, as_transform, as_vector, describe

__all__ = ["Shape", "ShapeKind", "frame_of_axis", "read_scene", "read_shape"]

ShapeKind = Literal["box", "sphere", "capsule", "points", "plane", "mesh"]


@dataclass(frozen=True, eq=False)
class Shape:
    """One obstacle as the viewer draws it, in the base frame [m].

    Attributes:
        kind: What it is.
        center: Its centre (a point of the plane for ``"plane"``), shape ``(3,)``.
        rotation: Its orientation in the base frame, shape ``(3, 3)`` (a
            capsule's and a plane's local z is their axis and normal).
        size: Box edge lengths; ``(r, r, length)`` of a capsule (``length``
            between the two sphere centres); ``(r, r, r)`` of a sphere or of
            each point of a cloud; zeros for a plane.
        points: The cloud's points, or a mesh's vertices in its own frame,
            shape ``(K, 3)``; ``(0, 3)`` otherwise.
        name: A label.
        faces: A mesh's triangles (indices of ``points``), shape ``(T, 3)``;
            ``(0, 3)`` otherwise.
    """

    kind: ShapeKind
    center: FloatArray
    rotation: FloatArray
    size: FloatArray
    points: FloatArray
    name: str
    faces: IntArray = field(default_factory=lambda: np.zeros((0, 3), dtype=np.int64))


def _get(obstacle: Any, key: str) -> Any:
    if isinstance(obstacle, Mapping):
        return obstacle.get(key)
    return getattr(obstacle, key, None)


def _has(obstacle: Any, *keys: str) -> bool:
    return all(_get(obstacle, key) is not None for key in keys)


def frame_of_axis(axis: FloatArray) -> FloatArray:
    """A rotation whose z column is ``axis`` (a unit vector), shape ``(3, 3)``."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, axis)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(axis, x), axis])


def _label(obstacle: Any, index: int, kind: str) -> str:
    name = _get(obstacle, "name")
    return name if isinstance(name, str) and name else f"{kind}{index}"


def _shape(
    kind: ShapeKind, center: Any, rotation: Any, size: Any, name: str, points: Any = None
) -> Shape:
    cloud = np.zeros((0, 3)) if points is None else points
    return Shape(kind, np.asarray(center), np.asarray(rotation), np.asarray(size), cloud, name)


def read_shape(obstacle: Any, index: int = 0, argument: str = "scene") -> Shape:
    """One obstacle as a :class:`Shape` (the table of the module docstring).

    Every coordinate and size is within ``MAX_LENGTH`` (1e6 m), as a
    ``cukekin.Scene`` keeps them: a 1e308 would overflow what the browser draws.

    Args:
        obstacle: The obstacle (an object or a mapping).
        index: Its place in the scene, for its default name and messages.
        argument: The argument it came in, for messages.

    Returns:
        The shape.

    Raises:
        InvalidArgumentError: nothing in it says what to draw, or a value is
            not finite or beyond 1e6 m, a radius or size is not > 0.
        ShapeError: a point or a size does not have 3 values.
    """
    shape = _read_shape(obstacle, index, argument)
    for field_name in ("center", "size", "points"):
        values = np.asarray(getattr(shape, field_name))
        if not (np.abs(values) <= MAX_LENGTH).all():
            raise InvalidArgumentError(
                f"{argument}[{index}]",
                f"coordinates and sizes within {MAX_LENGTH:g} m (as a Scene keeps them)",
                f"a {shape.kind} whose {field_name} goes beyond",
            )
    return shape


def _read_shape(obstacle: Any, index: int, argument: str) -> Shape:
    """:func:`read_shape` before its bound on coordinates and sizes."""
    where = f"{argument}[{index}]"
    eye = np.eye(3)
    if _has(obstacle, "vertices", "triangles"):
        return _mesh(obstacle, where, _label(obstacle, index, "mesh"))
    if _has(obstacle, "p0", "p1", "radius"):
        p0 = as_vector(_get(obstacle, "p0"), f"{where}.p0", 3)
        p1 = as_vector(_get(obstacle, "p1"), f"{where}.p1", 3)
        if not (np.abs(np.concatenate([p0, p1])) <= MAX_LENGTH).all():  # before its length
            raise InvalidArgumentError(where, f"coordinates within {MAX_LENGTH:g} m", "larger")
        radius = as_float(_get(obstacle, "radius"), f"{where}.radius", positive=True, unit="m")
        length = float(np.linalg.norm(p1 - p0))
        axis = (p1 - p0) / length if length > 0.0 else np.array([0.0, 0.0, 1.0])
        size = (radius, radius, length)
        name = _label(obstacle, index, "capsule")
        return _shape("capsule", (p0 + p1) / 2.0, frame_of_axis(axis), size, name)
    if _has(obstacle, "points", "radius"):
        points = as_float_array(_get(obstacle, "points"), f"{where}.points", last=3)
        radius = as_float(_get(obstacle, "radius"), f"{where}.radius", positive=True, unit="m")
        cloud = points.reshape(-1, 3).copy()
        center = cloud.mean(axis=0) if len(cloud) else np.zeros(3)
        name = _label(obstacle, index, "points")
        return _shape("points", center, eye, (radius,) * 3, name, cloud)
    if _has(obstacle, "center", "radius"):
        center = as_vector(_get(obstacle, "center"), f"{where}.center", 3)
        radius = as_float(_get(obstacle, "radius"), f"{where}.radius", positive=True, unit="m")
        return _shape("sphere", center, eye, (radius,) * 3, _label(obstacle, index, "sphere"))
    if _has(obstacle, "center", "size"):
        center = as_vector(_get(obstacle, "center"), f"{where}.center", 3)
        edges = as_vector(_get(obstacle, "size"), f"{where}.size", 3, broadcast=True)
        if not (edges > 0.0).all():
            raise InvalidArgumentError(
                f"{where}.size", "edge lengths > 0 [m]", repr(edges.tolist())
            )
        rotation = _get(obstacle, "rotation")
        rot = eye if rotation is None else _rotation(rotation, f"{where}.rotation")
        return _shape("box", center, rot, edges, _label(obstacle, index, "box"))
    if _has(obstacle, "lower", "upper"):
        lower = as_vector(_get(obstacle, "lower"), f"{where}.lower", 3)
        upper = as_vector(_get(obstacle, "upper"), f"{where}.upper", 3)
        if not (lower < upper).all():
            raise InvalidArgumentError(
                f"{where}.upper", "each coordinate above lower", repr(upper.tolist())
            )
        name = _label(obstacle, index, "box")
        return _shape("box", (lower + upper) / 2.0, eye, upper - lower, name)
    if _has(obstacle, "normal", "offset"):
        normal = as_vector(_get(obstacle, "normal"), f"{where}.normal", 3)
        norm = float(np.linalg.norm(normal))
        if not norm > 0.0:
            raise InvalidArgumentError(f"{where}.normal", "a non-zero vector", "(0, 0, 0)")
        normal = normal / norm
        offset = as_float(_get(obstacle, "offset"), f"{where}.offset")
        name = _label(obstacle, index, "plane")
        return _shape("plane", normal * offset, frame_of_axis(normal), np.zeros(3), name)
    raise InvalidArgumentError(
        where,
        "an obstacle with vertices/triangles[/pose] (mesh), p0/p1/radius (capsule), "
        "points/radius, center/radius (sphere), center/size[/rotation] (box), lower/upper "
        "(box) or normal/offset (plane)",
        describe(obstacle),
    )


def _mesh(obstacle: Any, where: str, name: str) -> Shape:
    vertices = as_float_array(_get(obstacle, "vertices"), f"{where}.vertices", last=3)
    vertices = vertices.reshape(-1, 3)
    try:
        faces = np.asarray(_get(obstacle, "triangles"))
    except (TypeError, ValueError, OverflowError, RecursionError):  # ragged, say
        faces = np.zeros(0)
    if not np.issubdtype(faces.dtype, np.integer) or faces.ndim != 2 or faces.shape[1] != 3:
        raise ShapeError(f"{where}.triangles", "integer indices of shape (T, 3)", f"{faces.shape}")
    if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise InvalidArgumentError(
            f"{where}.triangles", f"indices from 0 to {len(vertices) - 1}", "out of range"
        )
    pose = _get(obstacle, "pose")
    transform = np.eye(4)
    if pose is not None:
        matrix = as_float_array(pose, f"{where}.pose")
        transform = as_transform(
            matrix.reshape(4, 4) if matrix.size == 16 else matrix, f"{where}.pose"
        )
    return Shape("mesh", transform[:3, 3], transform[:3, :3], np.ones(3), vertices, name, faces)


def _rotation(value: Any, name: str) -> FloatArray:
    matrix = as_float_array(value, name)
    if matrix.shape != (3, 3):
        raise ShapeError(name, "a rotation matrix of shape (3, 3)", f"shape {matrix.shape}")
    transform = np.eye(4)
    transform[:3, :3] = matrix
    return np.asarray(as_transform(transform, name)[:3, :3])


def _obstacles(scene: Any) -> list[Any]:
    if scene is None:
        return []
    held = _get(scene, "obstacles") if not isinstance(scene, (list, tuple)) else None
    if held is not None:
        scene = held
    if isinstance(scene, (str, bytes)):
        raise InvalidArgumentError("scene", "obstacles, a sequence of them or None", repr(scene))
    if isinstance(scene, Mapping) or not isinstance(scene, Iterable):
        return [scene]  # one obstacle (a record or an object)
    return list(scene)


def read_scene(scene: Any, targets: Any = None) -> tuple[list[Shape], FloatArray]:
    """The shapes and the target points of a scene (the module docstring says what it may be).

    Args:
        scene: None, an obstacle, a sequence of obstacles, or an object (or a
            mapping) with ``obstacles`` and optionally ``targets``.
        targets: Target points [m], shape ``(K, 3)`` or ``(3,)``, added to the
            scene's own; None for none.

    Returns:
        The shapes, and the targets as an array of shape ``(K, 3)``.

    Raises:
        InvalidArgumentError: an obstacle that cannot be drawn (the message
            names its place in ``scene``).
        ShapeError: targets that are not points.
    """
    shapes = [read_shape(obstacle, k) for k, obstacle in enumerate(_obstacles(scene))]
    rows = [np.zeros((0, 3))]
    own = None if scene is None or isinstance(scene, (list, tuple)) else _get(scene, "targets")
    for value, name in ((own, "scene.targets"), (targets, "targets")):
        if value is not None:
            points = as_float_array(value, name, last=3).reshape(-1, 3)
            if not (np.abs(points) <= MAX_LENGTH).all():
                raise InvalidArgumentError(name, f"points within {MAX_LENGTH:g} m", "larger ones")
            rows.append(points)
    return shapes, np.concatenate(rows)
