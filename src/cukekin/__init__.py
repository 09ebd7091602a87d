"""cukekin: kinematics of the 4-DOF cucumber-harvesting arm, on Pinocchio.

Units are SI throughout (m, rad, s). The documentation starts at docs/index.md.
"""

from __future__ import annotations

# First: CUKEKIN_SIMD is checked before a compiled module reads it.
from ._simd import simd_path  # isort: skip

from ._errors import (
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
    ShapeError,
    UnreachableTarget,
)
from ._simd import warn_if_capped as _warn_if_capped
from .calibration import (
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
from .cucumber import DEFAULT_AMAX, DEFAULT_VMAX, CucumberArm, joint_domain, workspace_boundary
from .ik import (
    IK_BRANCHES,
    IKSolution,
    IKStatus,
    NumericIKResult,
    NumericIKSolution,
    numeric_ik,
    solve_ik,
)
from .model import Arm, Convention, DHLink, DHTable, to_urdf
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

__version__ = "0.1.0"

__all__ = [
    "Arm",
    "BusError",
    "CAN_PERIOD",
    "Calibration",
    "CalibrationParameter",
    "Convention",
    "CucumberArm",
    "CukekinError",
    "DEFAULT_AMAX",
    "DEFAULT_VMAX",
    "DHLink",
    "DHTable",
    "FrameEncodeError",
    "FrameNotFound",
    "HarvestCycle",
    "IKNotConverged",
    "IKSolution",
    "IKStatus",
    "IK_BRANCHES",
    "InvalidArgumentError",
    "JointFault",
    "JointLimitError",
    "JointsSilent",
    "KeepOutBox",
    "KeepOutHalfSpace",
    "LimitCheck",
    "Measurements",
    "MissingDependency",
    "NonFiniteError",
    "NumericIKResult",
    "NumericIKSolution",
    "OffsetEstimate",
    "PathCheck",
    "PoseError",
    "ShapeError",
    "SimulatedArm",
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
    "estimate_joint_offsets",
    "gravity_torque",
    "joint_domain",
    "line_move",
    "min_duration",
    "numeric_ik",
    "observability_index",
    "plan_cycle",
    "pose_error",
    "read_measurements",
    "retarget",
    "sampled_cycloidal",
    "simd_path",
    "solve_ik",
    "to_urdf",
    "via_moves",
    "workspace_boundary",
    "write_measurements",
]
