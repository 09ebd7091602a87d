"""cukekin: kinematics of the 4-DOF cucumber-harvesting arm, on Pinocchio.

Units are SI throughout (m, rad, s). The documentation starts at docs/index.md.
"""

from __future__ import annotations

import importlib as _importlib
from typing import Any as _Any

# First: CUKEKIN_SIMD is checked before a compiled module reads it.
from ._simd import simd_path  # isort: skip

from ._errors import (
    BatchIndexError,
    BusError,
    CukekinError,
    FrameEncodeError,
    FrameNotFound,
    IKNotConverged,
    InvalidArgumentError,
    JointFault,
    JointLimitError,
    JointsSilent,
    MissingDependency,
    NonFiniteError,
    PlanningFailed,
    ShapeError,
    UnreachableTarget,
)
from ._simd import warn_if_capped as _warn_if_capped
from .calibration import (
    CalibratedCucumberArm,
    Calibration,
    CalibrationParameter,
    Measurements,
    OffsetEstimate,
    PoseError,
    SimulatedArm,
    calibrate,
    calibration_poses,
    estimate_joint_offsets,
    gravity_torque,
    observability_index,
    pose_error,
    read_measurements,
    write_measurements,
)
from .collision import (
    BoxObstacle,
    CapsuleObstacle,
    CollisionChecker,
    EndEffector,
    EndEffectorShape,
    MeshObstacle,
    Obstacle,
    PointsObstacle,
    Scene,
    SphereObstacle,
    default_end_effector,
    plan_path,
    plant_row,
)
from .cucumber import DEFAULT_AMAX, DEFAULT_VMAX, CucumberArm, joint_domain, workspace_boundary
from .ik import (
    IK_BRANCHES,
    IK_DEFAULTS,
    IKSolution,
    IKStatus,
    NumericIKResult,
    NumericIKSolution,
    numeric_ik,
    solve_ik,
)
from .model import (
    MAX_LINK_LENGTH,
    MAX_URDF_DEPTH,
    Arm,
    Convention,
    DHLink,
    DHTable,
    load_dh_table,
    save_dh_table,
    to_urdf,
)
from .motion import (
    CAN_PERIOD,
    HarvestCycle,
    KeepOutBox,
    KeepOutHalfSpace,
    LimitCheck,
    PathCheck,
    TimeLaw,
    Trajectory,
    Waypoint,
    approach_axis,
    check_limits,
    check_path,
    controller_clock,
    cycloidal,
    line_move,
    min_duration,
    plan_cycle,
    retarget,
    sampled_cycloidal,
    via_moves,
)
from .view import Viewer

_warn_if_capped()


def __getattr__(name: str) -> _Any:
    """``cukekin.canbus`` on first use: python-can and cantools load only when it is used."""
    if name == "canbus":
        return _importlib.import_module(".canbus", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__version__ = "0.1.0"

__all__ = [
    "Arm",
    "BatchIndexError",
    "BoxObstacle",
    "BusError",
    "CAN_PERIOD",
    "CalibratedCucumberArm",
    "Calibration",
    "CalibrationParameter",
    "CapsuleObstacle",
    "CollisionChecker",
    "Convention",
    "CucumberArm",
    "CukekinError",
    "DEFAULT_AMAX",
    "DEFAULT_VMAX",
    "DHLink",
    "DHTable",
    "EndEffector",
    "EndEffectorShape",
    "FrameEncodeError",
    "FrameNotFound",
    "HarvestCycle",
    "IKNotConverged",
    "IKSolution",
    "IKStatus",
    "IK_BRANCHES",
    "IK_DEFAULTS",
    "InvalidArgumentError",
    "JointFault",
    "JointLimitError",
    "JointsSilent",
    "KeepOutBox",
    "KeepOutHalfSpace",
    "LimitCheck",
    "MAX_LINK_LENGTH",
    "MAX_URDF_DEPTH",
    "Measurements",
    "MeshObstacle",
    "MissingDependency",
    "NonFiniteError",
    "NumericIKResult",
    "NumericIKSolution",
    "Obstacle",
    "OffsetEstimate",
    "PathCheck",
    "PlanningFailed",
    "PointsObstacle",
    "PoseError",
    "Scene",
    "ShapeError",
    "SimulatedArm",
    "SphereObstacle",
    "TimeLaw",
    "Trajectory",
    "UnreachableTarget",
    "Viewer",
    "Waypoint",
    "approach_axis",
    "calibrate",
    "calibration_poses",
    "check_limits",
    "check_path",
    "controller_clock",
    "cycloidal",
    "default_end_effector",
    "estimate_joint_offsets",
    "gravity_torque",
    "joint_domain",
    "line_move",
    "load_dh_table",
    "min_duration",
    "numeric_ik",
    "observability_index",
    "plan_cycle",
    "plan_path",
    "plant_row",
    "pose_error",
    "read_measurements",
    "retarget",
    "sampled_cycloidal",
    "save_dh_table",
    "simd_path",
    "solve_ik",
    "to_urdf",
    "via_moves",
    "workspace_boundary",
    "write_measurements",
]
