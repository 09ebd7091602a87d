"""Collisions: the scene, the arm's geometry, batched checks, path checks, planning."""

from ._checker import CollisionChecker, SampledPath
from ._geometry import ArmShape, EndEffector, EndEffectorShape, default_end_effector
from ._obstacles import (
    BoxObstacle,
    CapsuleObstacle,
    MeshObstacle,
    Obstacle,
    PointsObstacle,
    SphereObstacle,
)
from ._planner import plan_path
from ._plant_row import PlantRow, plant_row
from ._report import CollisionReport
from ._scene import Scene

__all__ = [
    "ArmShape",
    "BoxObstacle",
    "CapsuleObstacle",
    "CollisionChecker",
    "CollisionReport",
    "EndEffector",
    "EndEffectorShape",
    "MeshObstacle",
    "Obstacle",
    "PlantRow",
    "PointsObstacle",
    "SampledPath",
    "Scene",
    "SphereObstacle",
    "default_end_effector",
    "plan_path",
    "plant_row",
]
