"""The old name of ``cukekin.model._ik_solution``, for pickles: its result classes.

A pickle names the module that defined its classes and functions; those made
before the IK results, options and numerical solver moved to the model layer
name ``cukekin.ik._solution`` and load through these re-exports (new ones name the
model's module).
"""

from ..model._ik_solution import CucumberIKSolution, IKSolution, IKStatus, _restored

__all__ = ["CucumberIKSolution", "IKSolution", "IKStatus", "_restored"]
