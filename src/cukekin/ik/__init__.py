"""Inverse kinematics: results, solver objects (closed form, numerical) and options."""

from ._batched_numeric import NumericIK, NumericIKSolution, solve_ik
from ._closed_form import BRANCHES as IK_BRANCHES
from ._closed_form import ClosedFormIK
from ._numeric import NumericIKResult, numeric_ik
from ._options import IK_DEFAULTS, IKOptions
from ._solution import CucumberIKSolution, IKSolution, IKStatus

__all__ = [
    "IK_BRANCHES",
    "IK_DEFAULTS",
    "ClosedFormIK",
    "CucumberIKSolution",
    "IKOptions",
    "IKSolution",
    "IKStatus",
    "NumericIK",
    "NumericIKResult",
    "NumericIKSolution",
    "numeric_ik",
    "solve_ik",
]
