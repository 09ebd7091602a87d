"""Inverse kinematics: results, solver objects (closed form, numerical) and options."""

from ..model._ik_options import IK_DEFAULTS, IKOptions
from ..model._ik_solution import CucumberIKSolution, IKSolution, IKStatus
from ..model._numeric_ik import NumericIK, NumericIKSolution, solve_ik
from ._closed_form import BRANCHES as IK_BRANCHES
from ._closed_form import ClosedFormIK
from ._numeric import NumericIKResult, numeric_ik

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
