"""The paper's arm: its geometry, closed-form FK and Jacobian, and workspace."""

from ._arm import DEFAULT_AMAX, DEFAULT_VMAX, JOINT_NAMES, CucumberArm
from ._workspace import joint_domain, workspace_boundary

__all__ = [
    "DEFAULT_AMAX",
    "DEFAULT_VMAX",
    "JOINT_NAMES",
    "CucumberArm",
    "joint_domain",
    "workspace_boundary",
]
