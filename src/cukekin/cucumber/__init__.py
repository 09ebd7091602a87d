"""The paper's arm: its geometry, closed-form FK and Jacobian, and workspace."""

from ._arm import JOINT_NAMES, CucumberArm
from ._workspace import joint_domain, workspace_boundary

__all__ = ["JOINT_NAMES", "CucumberArm", "joint_domain", "workspace_boundary"]
