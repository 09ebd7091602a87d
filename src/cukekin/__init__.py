"""cukekin: kinematics of the 4-DOF cucumber-harvesting arm, on Pinocchio.

Units are SI throughout (m, rad, s). The documentation starts at docs/index.md.
"""

from __future__ import annotations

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
from .calibration import OffsetEstimate, PoseError, estimate_joint_offsets, pose_error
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
    sampled_cycloidal,
    via_moves,
)
from .view import Viewer

__version__ = "0.1.0"

__all__ = [
    "Arm",
    "BusError",
    "CAN_PERIOD",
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
    "MissingDependency",
    "NonFiniteError",
    "NumericIKResult",
    "NumericIKSolution",
    "OffsetEstimate",
    "PathCheck",
    "PoseError",
    "ShapeError",
    "Trajectory",
    "UnreachableTarget",
    "Viewer",
    "Waypoint",
    "approach_axis",
    "check_limits",
    "check_path",
    "controller_clock",
    "cycloidal",
    "estimate_joint_offsets",
    "joint_domain",
    "line_move",
    "min_duration",
    "numeric_ik",
    "plan_cycle",
    "pose_error",
    "sampled_cycloidal",
    "solve_ik",
    "to_urdf",
    "via_moves",
    "workspace_boundary",
]
