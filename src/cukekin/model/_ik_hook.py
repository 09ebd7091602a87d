"""Where the numerical IK behind :meth:`cukekin.Arm.ik` plugs in.

The solver lives in the ``ik`` layer, above ``model``: ``cukekin.ik`` registers it
here at import, so that ``model`` never imports ``ik`` (tests/test_layering.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .._errors import CukekinError

__all__ = ["ik_solver", "register_ik_solver"]

_SOLVER: list[Callable[..., Any]] = []


def register_ik_solver(solver: Callable[..., Any]) -> None:
    """Install the numerical IK behind :meth:`Arm.ik`.

    Args:
        solver: ``solver(arm, target, **options) -> IKSolution``.
    """
    _SOLVER[:] = [solver]


def ik_solver() -> Callable[..., Any]:
    """The installed solver.

    Raises:
        CukekinError: none is installed (``cukekin.ik`` was not imported).
    """
    if not _SOLVER:
        raise CukekinError("the numerical IK is not loaded: import cukekin")
    return _SOLVER[0]
