"""Where the numerical IK solver behind :meth:`cukekin.Arm.ik` plugs in.

The solver class (:class:`cukekin.NumericIK`) lives in the ``ik`` layer, above
``model``, and takes the arm it solves for: ``cukekin.ik`` registers the class here
at import, so that ``model`` never imports ``ik`` (tests/test_layering.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .._errors import CukekinError

__all__ = ["default_solver", "register_default_solver"]

_SOLVER: list[Callable[[Any], Any]] = []


def register_default_solver(solver: Callable[[Any], Any]) -> None:
    """Install the class of the solver behind :attr:`Arm.ik_solver`.

    Args:
        solver: ``solver(arm) -> a solver`` with ``solve(target, *, q_near, strict)``,
            ``replace(**options)`` and ``closed_form``.
    """
    _SOLVER[:] = [solver]


def default_solver() -> Callable[[Any], Any]:
    """The installed solver class.

    Raises:
        CukekinError: none is installed (``cukekin.ik`` was not imported).
    """
    if not _SOLVER:
        raise CukekinError("the numerical IK is not loaded: import cukekin")
    return _SOLVER[0]
