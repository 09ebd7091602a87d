"""The old name of ``cukekin.model._numeric_ik``, for pickles: the solver and its result.

A pickle names the module that defined its classes and functions; those made
before the IK results, options and numerical solver moved to the model layer
name ``cukekin.ik._batched_numeric`` and load through these re-exports (new ones name the
model's module).
"""

from ..model._numeric_ik import NumericIK, NumericIKSolution, solve_ik

__all__ = ["NumericIK", "NumericIKSolution", "solve_ik"]
