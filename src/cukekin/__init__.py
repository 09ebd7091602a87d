"""cukekin: kinematics of the 4-DOF cucumber-harvesting arm, on Pinocchio.

Units are SI throughout (m, rad). See https://github.com/ (docs/index.md).
"""

from __future__ import annotations

from ._analytic_ik import BRANCHES as IK_BRANCHES
from ._arm import Arm
from ._cucumber import CucumberArm
from ._dh import Convention, DHLink, DHTable
from ._error_analysis import OffsetEstimate, PoseError, estimate_joint_offsets, pose_error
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
from ._harvest import DEFAULT_AMAX, DEFAULT_VMAX, HarvestCycle, Waypoint, plan_cycle
from ._ik_solution import IKSolution, IKStatus
from ._numeric_ik import NumericIKResult, numeric_ik
from ._path_check import (
    KeepOutBox,
    KeepOutHalfSpace,
    LimitCheck,
    PathCheck,
    check_limits,
    check_path,
)
from ._trajectory import (
    CAN_PERIOD,
    Trajectory,
    controller_clock,
    cycloidal,
    min_duration,
    sampled_cycloidal,
)
from ._urdf import to_urdf
from ._workspace import joint_domain, workspace_boundary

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
    "OffsetEstimate",
    "PathCheck",
    "PoseError",
    "ShapeError",
    "Trajectory",
    "UnreachableTarget",
    "Waypoint",
    "check_limits",
    "check_path",
    "controller_clock",
    "cycloidal",
    "estimate_joint_offsets",
    "joint_domain",
    "min_duration",
    "numeric_ik",
    "plan_cycle",
    "pose_error",
    "sampled_cycloidal",
    "to_urdf",
    "workspace_boundary",
]
