"""The scene and the arm as the compiled core's arrays (``cukekin._core.col``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._core.col import Checker as CoreChecker
from .._errors import InvalidArgumentError
from .._typing import FloatArray
from . import _obstacles as records
from ._geometry import KIND_CODES, ArmShape, rows12
from ._obstacles import Obstacle

__all__ = ["SceneArrays", "axis_frame", "core_checker", "scene_arrays"]


def axis_frame(p0: FloatArray, p1: FloatArray) -> FloatArray:
    """The transform of a capsule or cylinder from ``p0`` to ``p1``: z along it, at its middle."""
    vector = p1 - p0
    z = vector / float(np.linalg.norm(vector))
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    frame = np.eye(4)
    frame[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    frame[:3, 3] = 0.5 * (p0 + p1)
    return frame


class SceneArrays:
    """The scene's shapes, one row each (a point cloud: one ball per point).

    Attributes:
        kinds: Shape codes, shape ``(E,)``.
        params: Sizes [m], shape ``(E, 3)``.
        placements: Shape-to-base transforms, shape ``(E, 4, 4)``.
        owner: Index of the obstacle each row belongs to, shape ``(E,)``.
        first: Row of each obstacle's first shape, shape ``(O,)``.
        vertices: The mesh rows' vertices [m] in their frames, concatenated in
            row order, shape ``(V, 3)`` (a mesh row's params: its vertex and
            triangle counts).
        triangles: Their triangles (indices within their mesh), shape ``(T, 3)``.
    """

    def __init__(self, obstacles: tuple[Obstacle, ...]) -> None:
        kinds: list[FloatArray] = []
        params: list[FloatArray] = []
        placements: list[FloatArray] = []
        owner: list[FloatArray] = []
        first = []
        meshes: list[records.MeshObstacle] = []
        rows = 0
        for k, obstacle in enumerate(obstacles):
            first.append(rows)
            if isinstance(obstacle, records.PointsObstacle):
                count = obstacle.points.shape[0]
                frames = np.broadcast_to(np.eye(4), (count, 4, 4)).copy()
                frames[:, :3, 3] = obstacle.points
                kind, size = KIND_CODES["sphere"], (obstacle.radius, 0.0, 0.0)
            elif isinstance(obstacle, records.MeshObstacle):
                count = 1
                meshes.append(obstacle)
                kind = KIND_CODES["mesh"]
                size = (obstacle.vertices.shape[0], obstacle.triangles.shape[0], 0.0)
                frames = obstacle.transform_mesh_to_base[None]
            else:
                count = 1
                kind, size, frame = _one(obstacle)
                frames = frame[None]
            kinds.append(np.full(count, kind))
            params.append(np.broadcast_to(np.array(size), (count, 3)))
            placements.append(frames)
            owner.append(np.full(count, k))
            rows += count
        self.kinds = np.concatenate(kinds).astype(np.int32) if kinds else np.zeros(0, np.int32)
        self.params = np.concatenate(params) if params else np.zeros((0, 3))
        self.placements = np.concatenate(placements) if placements else np.zeros((0, 4, 4))
        self.owner = np.concatenate(owner).astype(np.int64) if owner else np.zeros(0, np.int64)
        self.first = np.array(first, dtype=np.int64)
        self.vertices = np.concatenate([m.vertices for m in meshes]) if meshes else np.zeros((0, 3))
        self.triangles = (
            np.concatenate([m.triangles for m in meshes]) if meshes else np.zeros((0, 3), np.int64)
        )


def _one(obstacle: Obstacle) -> tuple[int, tuple[float, float, float], FloatArray]:
    if isinstance(obstacle, records.CapsuleObstacle):
        p0, p1 = np.array(obstacle.p0), np.array(obstacle.p1)
        size = (obstacle.radius, obstacle.length, 0.0)
        return KIND_CODES["capsule"], size, axis_frame(p0, p1)
    frame = np.eye(4)
    if isinstance(obstacle, records.BoxObstacle):
        frame[:3, :3] = obstacle.rotation_matrix
        frame[:3, 3] = obstacle.center
        return KIND_CODES["box"], obstacle.size, frame
    assert isinstance(obstacle, records.SphereObstacle)  # the union's last member
    frame[:3, 3] = obstacle.center
    return KIND_CODES["sphere"], (obstacle.radius, 0.0, 0.0), frame


def scene_arrays(obstacles: tuple[Obstacle, ...]) -> SceneArrays:
    """The rows of a scene's obstacles."""
    return SceneArrays(obstacles)


# The core's refusal of a mesh without a triangle of positive area (shapes.cpp).
_NO_AREA = "a mesh needs a triangle of positive area"


def core_checker(
    robot: Any,
    links: Any,
    tool: list[ArmShape],
    scene: SceneArrays,
    pairs: list[tuple[int, int]],
) -> Any:
    """A ``_core.col.Checker`` of the arm's shapes, the scene's and the self pairs.

    ``robot`` is the arm's ``_core.robot.Robot`` and ``links`` the collision geometry it
    keeps (:func:`._geometry.link_geometry`): the Checker takes the arm's model and its
    links' shapes there, in C++ (nothing crosses as text or as arrays again), and the arm's
    ``q``, mimic joints expanded there. ``tool``: the end-effector's primitives, after the
    links' (the self pairs index both in that order).
    """
    tool_kinds = np.array([KIND_CODES[s.kind] for s in tool], dtype=np.int32)
    tool_params = np.array([s.params for s in tool], dtype=np.float64).reshape(-1, 3)
    tool_frames = np.array([s.transform_shape_to_joint for s in tool]).reshape(-1, 4, 4)
    tool_joints = np.array([s.joint for s in tool], dtype=np.int32)
    try:
        return CoreChecker(
            robot,
            links,
            tool_kinds,
            np.ascontiguousarray(tool_params),
            rows12(tool_frames),
            tool_joints,
            np.ascontiguousarray(scene.kinds),
            np.ascontiguousarray(scene.params, dtype=np.float64),
            rows12(scene.placements),
            np.ascontiguousarray(scene.vertices, dtype=np.float64),
            np.ascontiguousarray(scene.triangles, dtype=np.int32),
            np.array(pairs, dtype=np.int32).reshape(-1, 2),
        )
    except ValueError as exc:
        if str(exc) != _NO_AREA:
            raise
        # Only a link's mesh gets here: a scene mesh is refused when it is added.
        raise InvalidArgumentError(
            "arm",
            "collision meshes each with a triangle of positive area (the checker leaves "
            "out those of zero area)",
            "a link mesh whose triangles all have zero area",
        ) from None
