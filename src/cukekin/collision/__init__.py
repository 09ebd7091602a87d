"""Collisions: the scene, the arm's geometry, batched checks, path checks, planning."""

from ._checker import CollisionChecker, SampledPath
from ._geometry import ArmShape, EndEffector, EndEffectorShape, default_end_effector
from ._mesh_file import MESH_FORMATS
from ._meshes import MAX_MESH_BYTES, MAX_MESH_TRIANGLES, example_robot_data_folder
from ._obstacles import (
    MAX_MESH_SCALE,
    MAX_SCENE_POINTS,
    MIN_MESH_SCALE,
    BoxObstacle,
    CapsuleObstacle,
    MeshObstacle,
    Obstacle,
    PointsObstacle,
    SphereObstacle,
)
from ._planner import PlannedPath, plan_path
from ._plant_row import PlantRow, plant_row
from ._report import CollisionReport
from ._scene import Scene
from ._self_pairs import DisabledPair, DisableReason, SelfCollisionPairs, self_collision_pairs

__all__ = [
    "ArmShape",
    "BoxObstacle",
    "CapsuleObstacle",
    "CollisionChecker",
    "CollisionReport",
    "DisableReason",
    "DisabledPair",
    "EndEffector",
    "EndEffectorShape",
    "MAX_MESH_BYTES",
    "MAX_MESH_SCALE",
    "MAX_MESH_TRIANGLES",
    "MAX_SCENE_POINTS",
    "MESH_FORMATS",
    "MIN_MESH_SCALE",
    "MeshObstacle",
    "Obstacle",
    "PlannedPath",
    "PlantRow",
    "PointsObstacle",
    "SampledPath",
    "Scene",
    "SelfCollisionPairs",
    "SphereObstacle",
    "default_end_effector",
    "example_robot_data_folder",
    "plan_path",
    "plant_row",
    "self_collision_pairs",
]
