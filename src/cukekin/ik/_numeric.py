"""Numerical inverse kinematics on any Pinocchio model (Levenberg-Marquardt).

Generic over ``pinocchio.Model`` and frame: a position target (3 task rows,
Jacobian in LOCAL_WORLD_ALIGNED axes) or a full SE3 target (6 rows, the error
``log6(oMf^-1 oMd)`` and its Jacobian ``Jlog6 J_local``), plus optional linear
equality rows on the joints (the cucumber arm's wrist constraint
theta2 + theta3 + theta4 = pitch is one). Joint limits are kept by projecting
each step onto them; restarts from seeded random configurations escape local
minima and limit corners.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .._errors import CukekinError, FrameNotFound, IKNotConverged, InvalidArgumentError, ShapeError
from .._typing import FloatArray
from .._validate import as_float, as_float_array, describe

__all__ = ["NumericIKResult", "numeric_ik"]


@dataclass(frozen=True)
class NumericIKResult:
    """Outcome of :func:`numeric_ik`.

    Attributes:
        q: Best configuration found, shape ``(nq,)`` [rad].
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
        q = np.array(self.q, dtype=np.float64)
        q.setflags(write=False)
        object.__setattr__(self, "q", q)


def _frame_id(model: Any, frame: str | int) -> int:
    names = [f.name for f in model.frames]
    if isinstance(frame, str):
        if not model.existFrame(frame):
            raise FrameNotFound(frame, names)
        return int(model.getFrameId(frame))
    if isinstance(frame, (int, np.integer)) and 0 <= int(frame) < len(names):
        return int(frame)
    raise InvalidArgumentError("frame", f"a frame name or index < {len(names)}", describe(frame))


def _target(target: Any) -> tuple[Any, bool]:
    """``(target, is_se3)``: a 3-vector, or a pinocchio.SE3 / 4x4 transform."""
    if isinstance(target, pin.SE3):
        return target, True
    array = as_float_array(target, "target", expected="a position (3,) or a 4x4 transform")
    if array.shape == (3,):
        return array, False
    if array.shape == (4, 4):
        if not np.allclose(array[3], [0.0, 0.0, 0.0, 1.0]):
            raise InvalidArgumentError("target", "a homogeneous 4x4 transform", "a bad last row")
        rotation = array[:3, :3]
        if np.abs(rotation @ rotation.T - np.eye(3)).max() > 1e-9:
            raise InvalidArgumentError("target", "an orthonormal rotation block", "a non-rotation")
        return pin.SE3(rotation.copy(), array[:3, 3].copy()), True
    raise ShapeError("target", "shape (3,) or (4, 4)", f"shape {array.shape}")


def numeric_ik(
    model: Any,
    target: Any,
    frame: str | int,
    *,
    q0: Any = None,
    equality: tuple[Any, Any] | None = None,
    tolerance: float = 1e-12,
    max_iterations: int = 100,
    damping: float = 1e-12,
    restarts: int = 10,
    seed: int = 0,
    strict: bool = False,
) -> NumericIKResult:
    """Solve ``frame(q) = target`` by damped least squares (Levenberg-Marquardt).

    Each iteration solves ``(J^T J + lambda I) dq = J^T e`` with
    ``lambda = damping + |e|^2`` (Sugihara's choice: quadratic convergence near
    a regular solution, robust far from it), projects ``q + dq`` onto the
    joint limits and accepts the step only if the error falls; otherwise
    ``lambda`` grows tenfold.

    Args:
        model: A ``pinocchio.Model``.
        target: A position in the world frame [m], shape ``(3,)``; or an SE3
            pose (``pinocchio.SE3`` or a 4x4 transform) of the frame.
        frame: Frame name or index in ``model``.
        q0: First start, shape ``(nq,)``; the model's neutral configuration
            (clipped into the limits) when None.
        equality: Optional ``(A, b)``, extra task rows ``A q = b`` with ``A`` of
            shape ``(k, nv)`` and ``b`` of shape ``(k,)`` (revolute models).
        tolerance: Stop when the task error norm is below this.
        max_iterations: Iterations per start.
        damping: Constant part of the LM damping.
        restarts: Further starts, uniform inside the finite limits, drawn from
            ``numpy.random.default_rng(seed)``.
        seed: Seed of the restarts.
        strict: Raise :class:`IKNotConverged` instead of returning an
            unconverged result.

    Returns:
        A :class:`NumericIKResult` (the best over all starts).

    Raises:
        FrameNotFound: ``frame`` is not in the model (the message lists them).
        ShapeError: ``target``, ``q0`` or ``equality`` has the wrong shape.
        InvalidArgumentError: bad option values.
        IKNotConverged: with ``strict``, when no start converged.
    """
    if not isinstance(model, pin.Model):
        raise InvalidArgumentError("model", "a pinocchio.Model", describe(model))
    frame_id = _frame_id(model, frame)
    goal, se3 = _target(target)
    tolerance = as_float(tolerance, "tolerance", positive=True)
    damping = as_float(damping, "damping", nonnegative=True)
    for name, value in (("max_iterations", max_iterations), ("restarts", restarts)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
            raise InvalidArgumentError(name, "an integer >= 0", describe(value))
    nq, nv = model.nq, model.nv
    lower = np.array(model.lowerPositionLimit, dtype=np.float64)
    upper = np.array(model.upperPositionLimit, dtype=np.float64)
    if q0 is None:
        start = np.clip(np.array(pin.neutral(model)), lower, upper)
    else:
        start = as_float_array(q0, "q0", last=nq)
        if start.shape != (nq,):
            raise ShapeError("q0", f"shape ({nq},)", f"shape {start.shape}")
    rows_a = np.zeros((0, nv))
    rows_b = np.zeros(0)
    if equality is not None:
        rows_a = as_float_array(equality[0], "equality[0]", last=nv)
        rows_b = as_float_array(equality[1], "equality[1]")
        if rows_a.ndim != 2 or rows_b.shape != (rows_a.shape[0],) or nq != nv:
            raise ShapeError(
                "equality",
                f"(A, b) of shapes (k, {nv}) and (k,) on a model with nq == nv",
                f"shapes {rows_a.shape} and {rows_b.shape}",
            )
    data = model.createData()
    rng = np.random.default_rng(seed)
    finite = np.isfinite(lower) & np.isfinite(upper)

    def error_and_jacobian(q: FloatArray) -> tuple[FloatArray, FloatArray]:
        pin.forwardKinematics(model, data, q)
        placement = pin.updateFramePlacement(model, data, frame_id)
        if se3:
            error_pose = placement.actInv(goal)
            err = np.array(pin.log6(error_pose).vector)
            jac_local = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL)
            jac = np.array(pin.Jlog6(error_pose.inverse())) @ np.array(jac_local)
        else:
            err = goal - np.array(placement.translation)
            jac = np.array(
                pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)
            )[:3]
        if rows_a.shape[0]:
            err = np.concatenate([err, rows_b - rows_a @ q])
            jac = np.vstack([jac, rows_a])
        return err, jac

    best_q, best_norm = start, math.inf
    iterations = 0
    attempts = 0
    try:
        for attempt in range(restarts + 1):
            attempts += 1
            if attempt == 0:
                q = start.copy()
            else:
                q = np.array(pin.neutral(model))
                q[finite] = rng.uniform(lower[finite], upper[finite])
            err, jac = error_and_jacobian(q)
            norm = float(np.linalg.norm(err))
            lam_scale = 1.0
            for _ in range(max_iterations):
                if norm <= tolerance:
                    break
                iterations += 1
                lam = (damping + norm * norm) * lam_scale
                hessian = jac.T @ jac + lam * np.eye(nv)
                step = np.linalg.solve(hessian, jac.T @ err)
                trial = np.clip(np.array(pin.integrate(model, q, step)), lower, upper)
                trial_err, trial_jac = error_and_jacobian(trial)
                trial_norm = float(np.linalg.norm(trial_err))
                if trial_norm < norm:
                    q, err, jac, norm = trial, trial_err, trial_jac, trial_norm
                    lam_scale = max(lam_scale / 10.0, 1e-6)
                else:
                    lam_scale *= 10.0
                    if lam_scale > 1e12:
                        break  # stalled: restart
            if norm < best_norm:
                best_q, best_norm = q, norm
            if best_norm <= tolerance:
                break
    except (RuntimeError, ValueError, TypeError) as exc:  # Boost.Python / Eigen
        raise CukekinError(f"Pinocchio failed during numerical IK: {exc}") from exc
    result = NumericIKResult(best_q, best_norm <= tolerance, best_norm, iterations, attempts)
    if strict and not result.converged:
        raise IKNotConverged(best_norm, iterations)
    return result
