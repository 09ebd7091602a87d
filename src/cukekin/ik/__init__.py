"""Inverse kinematics: the result values, the solver objects (the paper's closed form,
the numerical IK) and the numerical IK's options."""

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
