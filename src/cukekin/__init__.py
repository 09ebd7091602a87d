"""cukekin: kinematics of the 4-DOF cucumber-harvesting arm, on Pinocchio.

Units are SI throughout (m, rad). See https://github.com/ (docs/index.md).
"""

from __future__ import annotations

from ._analytic_ik import BRANCHES as IK_BRANCHES
from ._arm import Arm
from ._cucumber import CucumberArm
from ._dh import Convention, DHLink, DHTable
from ._errors import (
    CukekinError,
    FrameNotFound,
    IKNotConverged,
    InvalidArgumentError,
    JointLimitError,
    NonFiniteError,
    ShapeError,
    UnreachableTarget,
)
from ._ik_solution import IKSolution, IKStatus
from ._numeric_ik import NumericIKResult, numeric_ik
from ._urdf import to_urdf
from ._workspace import joint_domain, workspace_boundary

__version__ = "0.1.0"

__all__ = [
    "Arm",
    "Convention",
    "CucumberArm",
    "CukekinError",
    "DHLink",
    "DHTable",
    "FrameNotFound",
    "IKNotConverged",
    "IKSolution",
    "IKStatus",
    "IK_BRANCHES",
    "InvalidArgumentError",
    "JointLimitError",
    "NonFiniteError",
    "NumericIKResult",
    "ShapeError",
    "UnreachableTarget",
    "joint_domain",
    "numeric_ik",
    "to_urdf",
    "workspace_boundary",
]
