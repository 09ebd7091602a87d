"""
Batched collision checks of an arm against a scene and itself (coal's C++ library).
"""

from typing import Annotated, overload

import numpy
from numpy.typing import NDArray

import cukekin._core.robot


PRUNE_SPHERES: int = 0

PRUNE_CAPSULES: int = 1

PRUNE_NONE: int = 2

PRUNE_UNFUSED: int = 3

PRUNE_FUSED: int = 4

FUSED_LANES: int = 8

FUSED_FREE: int = 0

FUSED_OPEN: int = 1

FUSED_HIT: int = 2

INNER_DEPTH: float = 0.0001

GJK_TOLERANCE: float = 1e-08

SHAPE_SPHERE: int = 0

SHAPE_BOX: int = 1

SHAPE_CAPSULE: int = 2

SHAPE_CYLINDER: int = 3

SHAPE_MESH: int = 4

MESH_FORMATS: str = 'dae obj stl'

def load_mesh_file(path: bytes, sx: float, sy: float, sz: float, max_bytes: int, max_triangles: int) -> tuple[NDArray[numpy.float64], NDArray[numpy.int32]]:
    """
    (vertices (V, 3), triangles (T, 3) int32) of a mesh file (its path as bytes) read by assimp through checked opens (regular files, max_bytes in all; see mesh_file.hpp); ValueError otherwise, its message what is wrong with the file.
    """

class Checker:
    """An arm's shapes and a scene's, held in C++ (read-only)."""

    @overload
    def __init__(self, robot: cukekin._core.robot.Robot, arm_kinds: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)], arm_params: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], arm_placements: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], arm_joints: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)], arm_vertices: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], arm_triangles: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)], scene_kinds: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)], scene_params: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], scene_placements: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], pairs: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)]) -> None:
        """
        Build from the arm's Robot (q is the robot's; its mimic joints are expanded here), the arm's shapes on its joints (a mesh shape takes the next of arm_vertices (V, 3) and arm_triangles (T, 3)), the scene's shapes in the base frame (its meshes take the next ones after the arm's) and the self pairs (p, 2).
        """

    @overload
    def __init__(self, robot: cukekin._core.robot.Robot, links: cukekin._core.robot.Geometry, tool_kinds: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)], tool_params: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], tool_placements: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], tool_joints: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)], scene_kinds: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)], scene_params: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], scene_placements: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], scene_vertices: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], scene_triangles: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)], pairs: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)]) -> None:
        """
        Build from the arm's Robot and the collision geometry it keeps (links: Robot.keep_geometry's, shared by the arm's checkers), the end-effector's primitives on the robot's joints (tool_...), the scene's shapes in the base frame (a mesh takes the next of scene_vertices (V, 3) and scene_triangles (T, 3)) and the self pairs (p, 2), which index the links' shapes, then the tool's.
        """

    @property
    def nq(self) -> int: ...

    @property
    def arm_count(self) -> int: ...

    @property
    def scene_count(self) -> int: ...

    @property
    def pair_count(self) -> int: ...

    @property
    def fused(self) -> bool: ...

    def free(self, q: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], margin: float, self_collision: bool, out: Annotated[NDArray[numpy.uint8], dict(order='C', device='cpu')], prune: int = 0) -> None:
        """
        1 per configuration (n, nq) with no pair closer than margin, into out (n,); prune: how pairs are pruned before coal (PRUNE_*: the same answers).
        """

    def self_hits(self, q: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.uint8], dict(order='C', device='cpu')]) -> None:
        """
        1 where self pair p of configuration i (n, nq) is in contact (coal, exact, no margin), into out (n, pair_count).
        """

    def free_one(self, q: object | None, margin: float, self_collision: bool) -> bool | None:
        """
        free of one plain configuration (nq,) on this thread; None if q is not plain or not finite.
        """

    def balls(self, shape: int, fine: bool) -> list[float]:
        """
        Arm shape's coarse or fine balls as a flat list of (x, y, z, radius) [m] rows in its frame.
        """

    def leaf_balls(self, shape: int) -> list[float]:
        """
        Arm shape's leaf balls (the third level, under its fine balls) as a flat list of (x, y, z, radius) [m] rows in its frame.
        """

    def leaf_groups(self, shape: int) -> list[int]:
        """
        first (fine + 1,): fine ball j's leaf balls are [first[j], first[j + 1]).
        """

    def inner_balls(self, shape: int) -> list[float]:
        """
        Arm shape's inner balls (inside its solid; none for a mesh that does not close) as a flat list of (x, y, z, radius) [m] rows in its frame.
        """

    def deep_hull(self, shape: int) -> list[float]:
        """
        Arm shape's deep hull (a convex solid inside a closed mesh's solid; none for a primitive or another mesh) as a flat list of (nx, ny, nz, offset) rows in its frame: x is inside when n . x < offset for every row.
        """

    def ball_groups(self, shape: int) -> list[int]:
        """
        first (coarse + 1,): coarse ball i's fine balls are [first[i], first[i + 1]).
        """

    def free_extra(self, q: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], margin: float, self_collision: bool, extra: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.uint8], dict(order='C', device='cpu')]) -> None:
        """
        free with margins added per row (n, arm_count + pair_count): one per arm shape (its scene pairs), then one per self pair.
        """

    def free_skip(self, q: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], margin: float, self_collision: bool, skip: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.uint8], dict(order='C', device='cpu')]) -> None:
        """
        free with, per row, the scene rows [skip[i, 0], skip[i, 1]) left out (n, 2): what the gripper may touch.
        """

    def fused_verdicts(self, q: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], margin: float, self_collision: bool, out: Annotated[NDArray[numpy.uint8], dict(order='C', device='cpu')]) -> None:
        """
        What the fused kernel's balls alone say of each configuration (n, nq): out[i] = FUSED_FREE (proven free), FUSED_OPEN (left to the exact path) or FUSED_HIT (proven colliding).
        """

    def first_not_free(self, q: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], margin: float, self_collision: bool, extra: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)]) -> int:
        """
        Index of the first configuration (n, nq) of an edge that is not free (n: all free), on this thread; extra: empty or margins (n, arm_count + pair_count) as free_extra's.
        """

    def clearance(self, q: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu', writable=False)], self_collision: bool, distance: Annotated[NDArray[numpy.float64], dict(order='C', device='cpu')], arm: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu')], other: Annotated[NDArray[numpy.int32], dict(order='C', device='cpu')]) -> None:
        """
        Smallest signed distance [m] per configuration and its pair (arm shape; scene shape >= 0, or -1 - arm shape) into distance, arm, other (n,).
        """
