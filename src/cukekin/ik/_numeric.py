"""Deprecated: numerical IK of one target on a ``pinocchio.Model``.

:func:`cukekin.solve_ik` (what :meth:`cukekin.Arm.ik` runs) is the one
numerical IK front. :func:`numeric_ik` (``q0``, :class:`NumericIKResult`) is
kept for one release: it warns, copies the model into the compiled core
(:meth:`cukekin.Arm.from_model`) and runs :func:`cukekin.solve_ik` on one
target with the same defaults (:data:`cukekin.IK_DEFAULTS`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .._errors import (
    FrameNotFound,
    IKNotConverged,
    InvalidArgumentError,
    NonFiniteError,
    ShapeError,
)
from .._typing import FloatArray
from .._validate import as_flag, as_float, as_float_array, as_int, describe, frozen_copy
from ..model._arm import Arm
from ..model._numeric_ik import solve_ik

__all__ = ["NumericIKResult", "numeric_ik", "numeric_ik_on_arm"]


@dataclass(frozen=True)
class NumericIKResult:
    """Outcome of :func:`numeric_ik`.

    Attributes:
        q: The solution, shape ``(nq,)`` [rad]; all NaN when not converged
            (anything else is refused, naming ``converged``).
        converged: Whether ``residual <= tolerance``.
        residual: Norm of the task error at ``q`` ([m] for positions; [m] and
            [rad] mixed for SE3; equality rows in their own units).
        iterations: Iterations over all attempts.
        attempts: Starts tried (1 + restarts used).
    """

    q: FloatArray
    converged: bool
    residual: float
    iterations: int
    attempts: int

    def __post_init__(self) -> None:
        converged = self.converged
        if isinstance(converged, np.ndarray) and converged.shape == () and converged.dtype == bool:
            converged = converged[()]
        if not isinstance(converged, (bool, np.bool_)):
            raise InvalidArgumentError("converged", "a bool", describe(self.converged))
        q = as_float_array(self.q, "q", finite=False)
        if q.ndim != 1:
            raise ShapeError("q", "shape (nq,)", f"shape {q.shape}")
        if converged and not np.isfinite(q).all():
            raise NonFiniteError("q", "finite angles in a converged result", repr(q.tolist()))
        if not converged and not np.isnan(q).all():  # documented: no solution, no angles
            raise InvalidArgumentError(
                "converged",
                "True for a q of angles (an unconverged result's q is all NaN)",
                f"False with q {q.tolist()!r}",
            )
        residual = self.residual
        if not (isinstance(residual, float) and residual == math.inf):  # inf: an overflow
            residual = as_float(residual, "residual", nonnegative=True)
        if converged and residual == math.inf:
            raise NonFiniteError("residual", "a finite residual in a converged result", "inf")
        object.__setattr__(self, "q", frozen_copy(q))
        object.__setattr__(self, "converged", bool(converged))
        object.__setattr__(self, "residual", residual)
        object.__setattr__(self, "iterations", as_int(self.iterations, "iterations", minimum=0))
        object.__setattr__(self, "attempts", as_int(self.attempts, "attempts", minimum=0))


def _frame_name(model: Any, frame: str | int) -> str:
    """The name of ``frame`` (a name or an index) in ``model``."""
    names = [f.name for f in model.frames]
    if isinstance(frame, str):
        if frame not in names:
            raise FrameNotFound(frame, names)
        return frame
    if (
        isinstance(frame, (int, np.integer))
        and not isinstance(frame, bool)
        and 0 <= int(frame) < len(names)
    ):
        return str(names[int(frame)])
    raise InvalidArgumentError("frame", f"a frame name or index < {len(names)}", describe(frame))


def _single_target(target: Any) -> Any:
    """Refuse batches: :func:`numeric_ik` solves one target."""
    if isinstance(target, pin.SE3):
        return target
    values = as_float_array(target, "target", expected="a position (3,) or a 4x4 transform")
    if values.shape not in ((3,), (4, 4)):
        raise ShapeError("target", "shape (3,) or (4, 4)", f"shape {values.shape}")
    return values


def _start(arm: Arm, q0: Any) -> Any:
    if q0 is None:
        return None
    start = arm.check_q(q0, "q0")
    if start.shape != (arm.n,):
        raise ShapeError("q0", f"shape ({arm.n},)", f"shape {start.shape}")
    return start


def numeric_ik(model: Any, target: Any, frame: str | int, **options: Any) -> NumericIKResult:
    """Deprecated: use :func:`cukekin.solve_ik` (or :meth:`Arm.ik`), ``q_near`` for ``q0``.

    Solves ``frame(q) = target`` by the compiled solver of
    :func:`cukekin.solve_ik` on one target, with its defaults
    (:data:`cukekin.IK_DEFAULTS`; an option passed as None takes them).

    Args:
        model: A ``pinocchio.Model``.
        target: A position in the world frame [m], shape ``(3,)``; or an SE3
            pose (``pinocchio.SE3`` or a 4x4 transform) of the frame.
        frame: Frame name or index in ``model``.
        **options: Those of :func:`numeric_ik_on_arm`: ``q0`` (the first
            start, shape ``(nq,)``), ``equality``, ``tolerance``,
            ``max_iterations``, ``damping``, ``restarts``, ``seed``, ``strict``.

    Returns:
        A :class:`NumericIKResult` (the best over all starts).

    Raises:
        FrameNotFound: ``frame`` is not in the model (the message lists them).
        ShapeError: ``target``, ``q0`` or ``equality`` has the wrong shape.
        InvalidArgumentError: bad option values.
        IKNotConverged: with ``strict``, when no start converged.
    """
    warnings.warn(
        "cukekin.numeric_ik is deprecated: use cukekin.solve_ik(cukekin.Arm.from_model(model, "
        "frame), target, q_near=q0) or Arm.ik (one numerical IK front, one set of defaults)",
        DeprecationWarning,
        stacklevel=2,
    )
    if not isinstance(model, pin.Model):
        raise InvalidArgumentError("model", "a pinocchio.Model", describe(model))
    arm = Arm.from_model(model, _frame_name(model, frame))
    return numeric_ik_on_arm(arm, target, **options)


def numeric_ik_on_arm(
    arm: Arm, target: Any, *, q0: Any = None, strict: bool = False, **options: Any
) -> NumericIKResult:
    """:func:`numeric_ik` on an arm's tool frame (no copy of the model).

    Args:
        arm: The arm.
        target: A position in the base frame [m], shape ``(3,)``; or a pose
            (``pinocchio.SE3`` or a 4x4 transform) of the tool frame.
        q0: First start, shape ``(nq,)``; the model's neutral configuration
            (clamped into the limits) when None.
        strict: Raise :class:`IKNotConverged` (an :class:`UnreachableTarget`)
            instead of returning an unconverged result.
        **options: :class:`cukekin.IKOptions` fields (``equality``,
            ``tolerance``, ``max_iterations``, ``damping``, ``restarts``,
            ``seed``, ``weights``); None takes the default.

    Returns:
        A :class:`NumericIKResult`.
    """
    if type(strict) is not bool:
        strict = as_flag(strict, "strict")
    solution = solve_ik(
        arm,
        _single_target(target),
        q_near=_start(arm, q0),
        **options,
    )
    result = _result(solution, arm)
    if strict and not result.converged:
        raise IKNotConverged(result.residual, result.iterations, solution.target)
    return result


def _result(solution: Any, arm: Arm) -> NumericIKResult:
    """The single-target result; where not converged, ``q`` is NaN (no solution to give)."""
    converged = bool(solution.all_ok)
    return NumericIKResult(
        solution.q if converged else np.full(arm.n, np.nan),
        converged,
        float(solution.error),
        int(solution.iterations),
        int(solution.attempts),
    )
