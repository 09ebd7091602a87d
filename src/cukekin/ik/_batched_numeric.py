"""Batched numerical IK of any arm, in the compiled core: Python validates, C++ solves.

Levenberg-Marquardt on the weighted error ``r(q) = [p(q) - p_goal; log3(R_goal^T R(q))]``
(position in base axes [m], rotation in tool axes [rad]). Each iteration solves
``(J^T W J + lambda I) dq = -J^T W r`` by Eigen's LDLT with ``lambda = damping +
mu |r|_W^2``: the floor ``damping`` keeps the matrix positive definite whatever
the Jacobian's rank. A step is projected onto the joint limits, and joints on a
limit that the step pushes outward are held there; a step that does not lower
the error grows ``mu`` tenfold, and a start that stalls (two accepted steps in a
row that lower the squared error by less than 10 %, or ``mu`` past 1e8) gives way
to a random one (uniform inside the limits, a function of ``seed`` and the
target's values only: a target alone and in a batch get the same answer).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np
import pinocchio as pin

from .._core.robot import IK_DAMPING, IK_MAX_ITERATIONS, IK_RESTARTS, IK_TOLERANCE
from .._errors import IKNotConverged, InvalidArgumentError, ShapeError
from .._typing import FloatArray
from .._validate import (
    as_float,
    as_float_array,
    as_float_array_or_bool,
    as_int,
    check_rotations,
    describe,
    frozen_copy,
)
from ..model._arm import Arm
from ..model._ik_hook import register_ik_solver
from ._solution import IKSolution, IKStatus

__all__ = ["MAX_IK_JOINTS", "MAX_IK_TOLERANCE", "MAX_WEIGHT_RATIO", "NumericIKSolution", "solve_ik"]

MAX_IK_JOINTS = 128
"""The most configuration entries (``arm.n``) the numerical IK takes: its memory grows
about cubically with the chain (400 joints take 2 GB for one call)."""

MAX_IK_TOLERANCE = 1e-3
"""The largest ``tolerance`` accepted [m, rad]: a looser one would report a miss as OK."""

MAX_WEIGHT_RATIO = 1e6
"""Weights: the largest is in [1e-6, 1e6], and every non-zero one is at least
1e-6 times the largest (a tinier weight hides the error it weighs)."""

IK_DEFAULTS: Mapping[str, float | int] = MappingProxyType(
    {
        "tolerance": IK_TOLERANCE,
        "damping": IK_DAMPING,
        "max_iterations": IK_MAX_ITERATIONS,
        "restarts": IK_RESTARTS,
    }
)
"""The numerical IK's defaults, read from the compiled core (``IKOptions``,
src/core/pinocchio/arm.hpp, exported as ``_core.robot.IK_<NAME>``), the only place
they are written: ``tolerance`` [m, rad], ``damping``, ``max_iterations`` (per
start; a target's budget is this times 1 + ``restarts``) and ``restarts``
(random starts after the first). An option passed as None takes its value from
here."""

_MAX_BUDGET = 2**20
"""Largest ``max_iterations`` and ``restarts`` accepted."""


def _per_target(
    value: Any,
    name: str,
    shape: tuple[int, ...],
    *,
    unsolved: np.ndarray | None = None,
    integer: bool = False,
) -> np.ndarray:
    """A locked copy of one value per target: counts >= 0, or errors >= 0.

    An error may be inf (an overflow), and NaN in the ``unsolved`` rows (a
    target that is not finite has no error).
    """
    values = as_float_array(value, name, finite=False)
    if values.shape != shape:
        raise ShapeError(name, f"one value per target, shape {shape}", f"shape {values.shape}")
    if integer:
        if not (np.isfinite(values).all() and (values == np.floor(values)).all()):
            raise InvalidArgumentError(name, "whole numbers", describe(value))
        if not ((values >= 0) & (values < 2**31)).all():
            raise InvalidArgumentError(name, "counts from 0 to 2**31 - 1", describe(value))
        return frozen_copy(values, np.int32)
    nan = np.isnan(values)
    if (values < 0.0).any() or (nan.any() and (unsolved is None or (nan & ~unsolved).any())):
        raise InvalidArgumentError(
            name, "error norms >= 0 (inf allowed; NaN only where not ok)", describe(value)
        )
    return frozen_copy(values)


class NumericIKSolution(IKSolution):
    """An :class:`IKSolution` of the numerical IK, with its error and effort per target.

    Args:
        target: Tool positions [m] ``(..., 3)`` or poses ``(..., 4, 4)``.
        q: Joint values, shape ``(..., nq)``; NaN where not ok.
        status: :class:`IKStatus` codes, shape ``(...)``.
        error: Weighted error norm at the best configuration found, also where
            not ok ([m] and [rad] mixed), shape ``(...)``.
        iterations: Iterations spent per target, over all starts, shape ``(...)``.
        attempts: Starts tried per target, shape ``(...)``.
    """

    __slots__ = ("_attempts", "_error", "_iterations")

    def __init__(
        self,
        target: Any,
        q: Any,
        status: Any,
        *,
        error: Any,
        iterations: Any,
        attempts: Any,
    ) -> None:
        super().__init__(target, q, status)
        shape = self.status.shape
        self._error = _per_target(error, "error", shape, unsolved=~self.ok)
        self._iterations = _per_target(iterations, "iterations", shape, integer=True)
        self._attempts = _per_target(attempts, "attempts", shape, integer=True)

    @property
    def error(self) -> FloatArray:
        """Weighted error norm at the best configuration ([m] and [rad]), shape ``(...)``."""
        result: FloatArray = self._error
        return result

    @property
    def iterations(self) -> np.ndarray:
        """Iterations spent per target, over all starts, shape ``(...)``."""
        result: np.ndarray = self._iterations
        return result

    @property
    def attempts(self) -> np.ndarray:
        """Starts tried per target, shape ``(...)``."""
        result: np.ndarray = self._attempts
        return result

    @property
    def residual(self) -> FloatArray:
        """Weighted error norm at ``q`` ([m] and [rad]), shape ``(...)``, NaN where not ok."""
        result: FloatArray = frozen_copy(np.where(self.ok, self._error, np.nan))
        return result

    def _row(self, row: int) -> NumericIKSolution:
        return NumericIKSolution(
            self.target[row],
            self.q[row],
            self.status[row],
            error=self._error[row],
            iterations=self._iterations[row],
            attempts=self._attempts[row],
        )

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle (and deep-copy) through the constructor, so the copy is sealed too."""
        options = {"error": self._error, "iterations": self._iterations, "attempts": self._attempts}
        return (functools.partial(NumericIKSolution, **options), (self.target, self.q, self.status))


def _targets(target: Any) -> tuple[FloatArray, bool]:
    """``(targets, is_pose)``: positions ``(..., 3)`` or poses ``(..., 4, 4)``, copied."""
    if isinstance(target, pin.SE3):
        return np.array(target.homogeneous, dtype=np.float64), True
    if isinstance(target, (list, tuple)) and target and all(isinstance(t, pin.SE3) for t in target):
        return np.array([t.homogeneous for t in target], dtype=np.float64), True
    want = "positions (..., 3), poses (..., 4, 4) or pinocchio.SE3"
    array = np.array(as_float_array(target, "target", finite=False, expected=want))
    if array.ndim >= 2 and array.shape[-2:] == (4, 4):
        source = target.dtype if isinstance(target, np.ndarray) else np.float64
        check_rotations(array, "target", source)
        return array, True
    if array.ndim >= 1 and array.shape[-1] == 3:
        return array, False
    raise ShapeError("target", want, f"shape {array.shape}")


def _weights(weights: Any, pose: bool) -> FloatArray:
    if weights is None:
        return np.ones(6)
    array = (
        weights if isinstance(weights, np.ndarray) else as_float_array_or_bool(weights, "weights")
    )
    if array.dtype == np.bool_:
        array = array.astype(np.float64)
    values = np.array(as_float_array(array, "weights"))
    if values.shape == (3,) and not pose:
        values = np.concatenate([values, np.zeros(3)])
    if values.shape != (6,):
        raise ShapeError(
            "weights", "6 entries (x, y, z, rx, ry, rz), or 3 for positions", f"{values.shape}"
        )
    if (values < 0.0).any() or not (values > 0.0).any():
        raise InvalidArgumentError("weights", "entries >= 0, one of them > 0", f"{values.tolist()}")
    largest = float(values.max())
    nonzero = values[values > 0.0]
    if (
        not 1.0 / MAX_WEIGHT_RATIO <= largest <= MAX_WEIGHT_RATIO
        or (nonzero < largest / MAX_WEIGHT_RATIO).any()
    ):
        raise InvalidArgumentError(
            "weights",
            f"the largest entry in [{1.0 / MAX_WEIGHT_RATIO:g}, {MAX_WEIGHT_RATIO:g}] and every "
            f"other either 0 or at least {1.0 / MAX_WEIGHT_RATIO:g} times the largest",
            f"{values.tolist()}",
        )
    return values


def _seeds(arm: Arm, q_near: Any, batch: tuple[int, ...]) -> FloatArray | None:
    if q_near is None:
        return None
    near = arm.check_q(q_near, "q_near")
    try:
        spread = np.broadcast_to(near, (*batch, arm.n))
    except ValueError:
        raise ShapeError(
            "q_near", f"a shape broadcastable to {(*batch, arm.n)}", f"shape {near.shape}"
        ) from None
    if near.ndim == 1:
        return np.ascontiguousarray(near[None])
    return np.ascontiguousarray(spread.reshape(-1, arm.n))


def _equality(arm: Arm, equality: Any) -> tuple[FloatArray, FloatArray]:
    nv = arm.nv
    if equality is None:
        return np.zeros((0, nv)), np.zeros(0)
    expected = f"(A, b) of shapes (k, {nv}) and (k,), k <= 64, on a model with nq == nv"
    if not isinstance(equality, (tuple, list)) or len(equality) != 2:
        raise InvalidArgumentError("equality", expected, describe(equality))
    a = np.ascontiguousarray(as_float_array(equality[0], "equality[0]"))
    b = np.ascontiguousarray(as_float_array(equality[1], "equality[1]"))
    if a.ndim != 2 or a.shape[1] != nv or b.shape != (a.shape[0],) or a.shape[0] > 64:
        raise ShapeError("equality", expected, f"shapes {a.shape} and {b.shape}")
    if arm.n != nv:
        raise InvalidArgumentError("equality", expected, f"a model with nq = {arm.n}, nv = {nv}")
    return a, b


def solve_ik(
    arm: Arm,
    target: Any,
    *,
    q_near: Any = None,
    weights: Any = None,
    equality: Any = None,
    tolerance: float | None = None,
    damping: float | None = None,
    max_iterations: int | None = None,
    restarts: int | None = None,
    seed: int = 0,
    strict: bool = False,
) -> NumericIKSolution:
    """Configurations that put the arm's tool frame on each target (what :meth:`Arm.ik` runs).

    Args:
        arm: The arm.
        target: Tool positions in the base frame [m], shape ``(..., 3)``; tool
            poses (``transform_tool_to_base``), shape ``(..., 4, 4)``; a
            ``pinocchio.SE3`` or a list of them. Non-finite rows get status
            ``NON_FINITE``.
        q_near: First start(s) [rad], broadcastable to ``(..., n)``, finite
            (it may lie outside the joint limits: it is only where the search
            starts, and every ok row is inside the limits); the model's neutral
            configuration (clamped into the limits) when None.
        weights: Per-axis weights ``(x, y, z, rx, ry, rz)`` >= 0 (booleans
            make a mask): position in base axes, rotation in tool axes; e.g.
            ``(1, 1, 1, 1, 1, 0)`` asks for a position and the approach
            direction (tool z) with the roll about it free. All ones if None.
            The largest weight is in [1e-6, 1e6] and every non-zero one at
            least 1e-6 times the largest (:data:`MAX_WEIGHT_RATIO`).
        equality: Optional ``(A, b)``: extra rows ``A q = b``, ``A`` of shape
            ``(k, nv)`` (models with nq == nv).
        tolerance: Success when the weighted error norm is <= this [m, rad],
            in (0, :data:`MAX_IK_TOLERANCE`] (1e-3);
            None: :data:`IK_DEFAULTS` (as for the three options below).
        damping: Floor of the LM damping lambda (> 0).
        max_iterations: Iterations per start, in [0, 2**20].
        restarts: Random starts after the first, in [0, 2**20].
        seed: Seed of the random starts (an integer in [0, 2**64)).
        strict: Raise :class:`IKNotConverged` (an :class:`UnreachableTarget`)
            if any target is not solved.

    Returns:
        A :class:`NumericIKSolution` (an :class:`IKSolution`): per target
        ``q`` (NaN where not ok), status and the residual. Every ok row is
        inside the limits. The statuses: ``OK``; ``OUT_OF_REACH``, the
        budget was spent without reaching the tolerance (an unreachable
        target always ends here); ``JOINT_LIMIT``, the same, with the best
        start ending on a joint limit; ``NON_FINITE``, the target holds NaN
        or an infinity (a non-finite ``q_near`` is a bad argument: it raises).
        Ctrl-C stops a batch within about 10 ms and raises
        ``KeyboardInterrupt``.

    Raises:
        ShapeError: ``target``, ``q_near``, ``weights`` or ``equality`` has a
            wrong shape.
        InvalidArgumentError: a bad value (a non-rigid transform, a negative
            weight or seed, a tolerance <= 0 or over :data:`MAX_IK_TOLERANCE`...),
            the argument named; ``arm`` with more than :data:`MAX_IK_JOINTS`
            configuration entries (the numerical IK's memory grows cubically).
        NonFiniteError: ``q_near`` holds NaN or an infinity.
        IKNotConverged: with ``strict``, when a target was not solved.
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "a cukekin.Arm (or CucumberArm)", describe(arm))
    if arm.n > MAX_IK_JOINTS:
        raise InvalidArgumentError(
            "arm",
            f"an arm of at most {MAX_IK_JOINTS} joint coordinates for the numerical IK "
            "(its memory grows cubically with the chain)",
            f"{arm.n} coordinates",
        )
    targets, pose = _targets(target)
    batch = targets.shape[:-2] if pose else targets.shape[:-1]
    w = _weights(weights, pose)
    seeds = _seeds(arm, q_near, batch)
    eq_a, eq_b = _equality(arm, equality)
    tolerance = as_float(_default(tolerance, "tolerance"), "tolerance", positive=True)
    if tolerance > MAX_IK_TOLERANCE:
        raise InvalidArgumentError(
            "tolerance", f"a tolerance in (0, {MAX_IK_TOLERANCE:g}] [m, rad]", f"{tolerance!r}"
        )
    damping = as_float(_default(damping, "damping"), "damping", positive=True)
    iterations_per_start = as_int(
        _default(max_iterations, "max_iterations"), "max_iterations", minimum=0, maximum=_MAX_BUDGET
    )
    restarts = as_int(_default(restarts, "restarts"), "restarts", minimum=0, maximum=_MAX_BUDGET)
    seed = as_int(seed, "seed", minimum=0, maximum=2**64 - 1)
    flat = np.ascontiguousarray(targets.reshape(-1, 16 if pose else 3))
    rows = flat.shape[0]
    q = np.empty((rows, arm.n))
    status = np.empty(rows, np.int8)
    error = np.empty(rows)
    iterations = np.empty(rows, np.int32)
    attempts = np.empty(rows, np.int32)
    arm._robot().ik(
        arm.tool_frame_id, flat, pose, seeds, w, tolerance, damping, iterations_per_start,
        restarts, seed, eq_a, eq_b, q, status, error, iterations, attempts,
    )  # fmt: skip
    solution = NumericIKSolution(
        targets,
        q.reshape(*batch, arm.n),
        status.reshape(batch),
        error=error.reshape(batch),
        iterations=iterations.reshape(batch),
        attempts=attempts.reshape(batch),
    )
    if strict and not solution.all_ok:
        row = int(np.argmax(status != IKStatus.OK))
        raise IKNotConverged(float(error[row]), int(iterations[row]), flat[row])
    return solution


def _default(value: Any, name: str) -> Any:
    """``value``, or the compiled core's default for ``name`` when it is None."""
    return IK_DEFAULTS[name] if value is None else value


register_ik_solver(solve_ik)
