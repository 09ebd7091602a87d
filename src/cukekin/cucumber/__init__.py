"""The paper's arm: its geometry, closed-form FK and Jacobian, and workspace."""

from ._arm import DEFAULT_AMAX, DEFAULT_VMAX, JOINT_NAMES, CucumberArm, approach_column
from ._workspace import joint_domain, workspace_boundary

__all__ = [
    "DEFAULT_AMAX",
    "DEFAULT_VMAX",
    "JOINT_NAMES",
    "CucumberArm",
    "approach_column",
    "joint_domain",
    "workspace_boundary",
]
