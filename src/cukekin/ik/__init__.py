"""Inverse kinematics: the result value, the paper's closed form, the numerical solver."""

from ._batched_numeric import IK_DEFAULTS, NumericIKSolution, solve_ik
from ._closed_form import BRANCHES as IK_BRANCHES
from ._numeric import NumericIKResult, numeric_ik
from ._solution import IKSolution, IKStatus

__all__ = [
    "IK_BRANCHES",
    "IK_DEFAULTS",
    "IKSolution",
    "IKStatus",
    "NumericIKResult",
    "NumericIKSolution",
    "numeric_ik",
    "solve_ik",
]
