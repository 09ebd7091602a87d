"""The paper's closed-form IK: the cucumber arm's solver object, the front of the kernel.

The kernel (``cukekin._core.ik``, src/core/ik/closed_form.hpp) holds the one
formulation of the closed form, the limit tolerance and the clipping rule, the
branch choice and the base-axis rule; this module validates the arguments,
hands the kernel contiguous float64 buffers, wraps the outputs in a
:class:`CucumberIKSolution`, and explains failures. Four kernel entry points
serve it: ``point_function`` (one plain target: a builtin function that makes the
:class:`CucumberIKSolution` itself, in C), ``solve_plain`` (a plain batch: a
C-contiguous float64 array and a float pitch, its result arrays made by the
kernel), ``solve`` (every other batch, and one target given any other way) and
``solve_all`` (every branch).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from math import isfinite
from typing import Any, cast

import numpy as np

from .._core.ik import LIMIT_TOLERANCE as _LIMIT_TOLERANCE
from .._core.ik import LIMIT_TOLERANCE_MAX as _LIMIT_TOLERANCE_MAX
from .._core.ik import REACH_TOLERANCE as _REACH_TOLERANCE
from .._core.ik import Solver
from .._errors import InvalidArgumentError, ShapeError, UnreachableTarget, quantity
from .._typing import FloatArray
from .._validate import (
    MAX_ELEMENTS,
    as_flag,
    as_float,
    as_float_array,
    check_finite,
    describe,
    out_of_memory,
    refuse_beyond_memory,
    result_array,
    sealed,
    size_of,
)
from ..model._ik_solution import (
    CucumberIKSolution,
    IKSolution,
    IKStatus,
    pitch_of,
    plain_batch,
)

__all__ = ["BRANCHES", "LIMIT_TOLERANCE", "LIMIT_TOLERANCE_MAX", "REACH_TOLERANCE", "ClosedFormIK"]

BRANCHES: tuple[tuple[int, int], ...] = ((1, -1), (1, 1), (-1, -1), (-1, 1))
"""``(waist, elbow)`` signs of the four branches, in the default order of
preference: waist +1 is theta1 = atan2(y, x), -1 is theta1 + pi; elbow -1 is
theta3 <= 0 (the paper's, elbow up), +1 is theta3 >= 0."""

LIMIT_TOLERANCE: float = _LIMIT_TOLERANCE
"""[rad] The limit tolerance of a row is ``min(LIMIT_TOLERANCE * (1 + rho^2 / S),
LIMIT_TOLERANCE_MAX)``, sized to the solver's rounding error (S = 2 l2 l3
|sin theta3|): an angle that close outside a limit is clipped onto it (docs/ik.md)."""

LIMIT_TOLERANCE_MAX: float = _LIMIT_TOLERANCE_MAX
"""[rad] The cap of a row's limit tolerance (the elbow straight), 2^-30 rad."""

REACH_TOLERANCE: float = _REACH_TOLERANCE
"""Relative: a wrist point this far past full stretch, as a fraction of
(l2 + l3)^2, is on the boundary (rounding of its own FK), not out of reach."""

FKPosition = Callable[[FloatArray], FloatArray]
"""Tool positions [m], shape ``(..., 3)``, of joint angles ``(..., 4)`` [rad]."""

_ZERO_PITCH = np.zeros(1)

# [bytes] per target, every array a call makes (tracemalloc's peak, tests/test_validate.py):
# the plain kernel's angles (32), status (1) and targets' copy (24); a general batch's rows,
# angles and status and the solution's sealed copies of them (2 x 57), 2 x 8 per pitch
# and 32 per q_near given one a target; every branch's (4 x 4 angles, 4 statuses) and the
# solution's copies of them and of the targets spread over the branches.
_PLAIN_BYTES = 32 + 1 + 24
_BATCH_BYTES = 2 * (32 + 1 + 24)
_PITCH_BYTES = 2 * 8
_NEAR_BYTES = 32
_ALL_BYTES = 24 + 2 * (128 + 4) + 4 * 24 + 20
_ZERO_PITCH.setflags(write=False)


class ClosedFormIK:
    """The paper's closed form: the cucumber arm's IK solver, and its failure diagnosis.

    Solves theta2 + theta3 + theta4 = ``pitch`` (the wrist pitch it carries into
    each solution, :class:`CucumberIKSolution`) for one target or a batch, in the
    compiled kernel. :attr:`cukekin.CucumberArm.ik_solver` is one; most callers
    use :meth:`cukekin.CucumberArm.ik`, which forwards here.

    Args:
        lengths: ``(l1, l2, l3, l4)`` [m], each > 0.
        lower: Lower joint limits [rad], 4 values.
        upper: Upper joint limits [rad], 4 values.
        fk_position: Tool positions [m] of joint angles ``(..., 4)``: the arm's
            own forward kinematics, which certifies each solution's residual
            (it must not hold the arm, so that the two do not form a cycle).
    """

    __slots__ = ("_core", "_fk_position", "_wide", "lengths", "lower", "solve_point", "upper")

    closed_form = True
    """Whether the solver is a closed form (exact, each target on its own): yes."""

    def __init__(
        self,
        lengths: tuple[float, float, float, float],
        lower: tuple[float, float, float, float],
        upper: tuple[float, float, float, float],
        fk_position: FKPosition,
    ) -> None:
        self.lengths = lengths
        self.lower = lower
        self.upper = upper
        self._core = Solver(*lengths, lower, upper)
        self._fk_position = fk_position
        self._wide: Solver | None = None
        self.solve_point: Callable[[Any, Any], CucumberIKSolution | None] = cast(
            "Callable[[Any, Any], CucumberIKSolution | None]",
            self._core.point_function(CucumberIKSolution, fk_position),
        )
        """``solve_point(target, pitch)``: the solution of one target given plainly (a
        list or tuple of 3 floats, or a float64 array of shape (3,)) with a finite
        float pitch (or an int a float holds exactly, taken as ``float(pitch)``), one
        call of a builtin function that makes the :class:`CucumberIKSolution` in C
        (its slots as :func:`cukekin.model._ik_solution._fill` sets them); None for
        anything else (then :meth:`solve` validates it)."""

    def solve(
        self, target: Any, pitch: Any = 0.0, q_near: Any = None, *, strict: bool = False
    ) -> CucumberIKSolution:
        """Default-branch IK (or the branch nearest ``q_near``) of one target or a batch.

        Of the four branches (waist theta1 or theta1 + pi, elbow up or down) it
        returns, per target, the first inside the joint limits in the order of
        :data:`cukekin.IK_BRANCHES` (the paper's, elbow up, comes first), or with
        ``q_near`` the valid one nearest it (Euclidean in joint space). On the base
        axis (x = y = 0) theta1 is free: it is ``q_near[..., 0]`` clipped to the
        limits, else 0, and the status is ``SINGULAR``. Non-finite rows get status
        ``NON_FINITE``. Every call but :attr:`solve_point`'s one plain target takes
        the batch kernel once (a single target is a batch of shape ``()``); a plain
        batch (a C-contiguous float64 array, a float pitch, no ``q_near``) takes its
        one-call entry, which also makes the solution's arrays.

        Args:
            target: Tool positions [m], shape ``(3,)`` or ``(..., 3)``; any values.
            pitch: theta2 + theta3 + theta4 [rad]: a number, or one per target
                (broadcastable to ``(...)``).
            q_near: None, or configurations [rad] broadcastable to ``(..., 4)``.
            strict: Raise :class:`UnreachableTarget` for the first target not solved.

        Returns:
            The :class:`CucumberIKSolution`.

        Raises:
            ShapeError: ``target`` is not ``(..., 3)``, or ``pitch`` or ``q_near``
                does not broadcast to the batch.
            InvalidArgumentError: ``target`` is not real numbers, ``pitch`` or
                ``q_near`` is not finite real numbers, or ``strict`` is not a bool;
                the batch's angles would exceed ``MAX_ELEMENTS`` numbers or this
                machine's memory (named ``target``).
            UnreachableTarget: with ``strict``, for an unsolved target.
        """
        if type(strict) is not bool:
            strict = as_flag(strict, "strict")
        if q_near is None:
            if (
                isinstance(target, np.ndarray)
                and target.ndim
                and target.shape[-1] == 3
                and target.size // 3 * 4 <= MAX_ELEMENTS  # else a cap refuses it, first
            ):
                count = target.size // 3  # a broadcast view passes the input's checks
                shape = (*target.shape[:-1], 4)
                refuse_beyond_memory("target", count * _PLAIN_BYTES, shape)
            # A plain batch (a C-contiguous float64 array, a float pitch): one kernel call
            # that also makes the sealed arrays; None for anything else.
            try:
                plain = self._core.solve_plain(target, pitch)
            except MemoryError:  # only an ndarray target gets this far
                raise out_of_memory("target", (*target.shape[:-1], 4)) from None
            if plain is not None:
                solution = plain_batch(plain, pitch, self._fk_position)
                if strict and not solution.all_ok:
                    raise self.unreachable(solution)
                return solution
        if type(pitch) is not float or not isfinite(pitch):
            pitch = _pitch(pitch)
        points = as_float_array(target, "target", last=3, finite=False)
        batch = points.shape[:-1]
        n = math.prod(batch)
        # The angles' cap (MAX_ELEMENTS) before anything is allocated: a broadcast view
        # passes the input's cap with 4/3 as many angles; then no MemoryError escapes.
        each = _BATCH_BYTES
        if type(pitch) is not float and size_of(pitch) > 1:
            each += _PITCH_BYTES
        if q_near is not None and size_of(q_near) > 4:
            each += _NEAR_BYTES
        if 4 * n <= MAX_ELEMENTS:  # else result_array's cap refuses it, first
            refuse_beyond_memory("target", n * each, (*batch, 4))
        q = result_array((n, 4), "target")
        try:
            rows = np.ascontiguousarray(points.reshape(-1, 3))
            pitches, pitch_value = _pitch_rows(pitch, batch)
            near_rows = None if q_near is None else _near_rows(q_near, batch)
            status = np.empty((n,), np.int8)
            # The solution keeps its own copy of the targets: the kernel makes it while
            # reading them, unless the conversion above already made a new array.
            copy = np.empty((n, 3)) if np.may_share_memory(rows, target) else None
            self._core.solve(rows, pitches, near_rows, q, status, copy)
            solution = CucumberIKSolution.of_kernel(
                sealed((rows if copy is None else copy).reshape((*batch, 3))),
                sealed(q.reshape((*batch, 4))),
                sealed(status.reshape(batch)),
                pitch_value,
                self._fk_position,
            )
        except MemoryError:
            raise out_of_memory("target", (*batch, 4)) from None
        if strict and not solution.all_ok:
            raise self.unreachable(solution)
        return solution

    def pitch_of(self, q: FloatArray) -> float | FloatArray:
        """The wrist pitch theta2 + theta3 + theta4 [rad] of checked joint angles.

        Args:
            q: Joint angles [rad], shape ``(..., 4)``.

        Returns:
            ``q[..., 1] + q[..., 2] + q[..., 3]``: a float for one configuration.
        """
        pitch = q[..., 1] + q[..., 2] + q[..., 3]
        return float(pitch) if pitch.ndim == 0 else np.asarray(pitch)

    def solve_all(self, target: Any, pitch: Any = 0.0) -> CucumberIKSolution:
        """Every branch, each with its own status.

        Args:
            target: Tool positions [m], shape ``(..., 3)``.
            pitch: theta2 + theta3 + theta4 [rad], a float or one per target.

        Returns:
            ``q`` shape ``(..., 4, 4)`` (branch, joint), ``status`` ``(..., 4)``,
            ``target`` broadcast to ``(..., 4, 3)``.
        """
        if type(pitch) is not float or not math.isfinite(pitch):
            pitch = _pitch(pitch)
        points = as_float_array(target, "target", last=3, finite=False)
        batch = points.shape[:-1]
        n = math.prod(batch)
        if 16 * n <= MAX_ELEMENTS:  # else result_array's cap refuses it, first
            refuse_beyond_memory("target", n * _ALL_BYTES, (*batch, 4, 4))
        q = result_array((n, 4, 4), "target")  # capped before anything is allocated
        try:
            flat = np.array(points.reshape(-1, 3))
            pitches, pitch_value = _pitch_rows(pitch, batch)
            status = np.empty((n, 4), np.int8)
            self._core.solve_all(flat, pitches, q, status)
            spread = np.broadcast_to(flat.reshape((*batch, 1, 3)), (*batch, 4, 3))
            return CucumberIKSolution(  # the constructor seals its own copies
                spread,
                q.reshape((*batch, 4, 4)),
                status.reshape((*batch, 4)),
                pitch_value,
                self._fk_position,
            )
        except MemoryError:
            raise out_of_memory("target", (*batch, 4, 4)) from None

    def unreachable(self, solution: IKSolution) -> UnreachableTarget:
        """Why the first unsolved target of ``solution`` has no solution.

        Args:
            solution: A result of :meth:`solve` with at least one row not ok.

        Returns:
            The :class:`UnreachableTarget` to raise: the annulus for
            ``OUT_OF_REACH`` (and for a ``JOINT_LIMIT`` row whose target is out of
            reach), the joint and limit the paper's branch violates most for
            ``JOINT_LIMIT``.

        Raises:
            InvalidArgumentError: ``solution`` is no :class:`IKSolution`, or every
                target of it is solved (nothing to explain).
        """
        if not isinstance(solution, IKSolution):
            raise InvalidArgumentError("solution", "an IKSolution", describe(solution))
        status = np.asarray(solution.status).reshape(-1)
        targets = np.asarray(solution.target).reshape(-1, 3)
        unsolved = status > IKStatus.SINGULAR
        if not unsolved.any():
            raise InvalidArgumentError(
                "solution",
                "a solution with an unsolved target",
                f"{status.size} target(s), none unsolved",
            )
        row = int(np.argmax(unsolved))
        code = IKStatus(int(status[row]))
        target = targets[row]
        pitch = pitch_of(solution)  # a generic solution's too (its .pitch is deprecated)
        pitch_row = pitch if type(pitch) is float else float(np.asarray(pitch).reshape(-1)[row])
        if code == IKStatus.NON_FINITE:
            return UnreachableTarget(target, "it is not finite")
        _, l2, l3, _ = self.lengths
        annulus = UnreachableTarget(
            target,
            f"the wrist point is outside the annulus {quantity(abs(l2 - l3))} .. "
            f"{quantity(l2 + l3, 'm')} around the shoulder "
            f"(pitch {quantity(pitch_row, 'rad')})",
        )
        if code == IKStatus.OUT_OF_REACH:
            return annulus
        if self._wide is None:  # the paper's branch without limits
            self._wide = Solver(*self.lengths, (-math.inf,) * 4, (math.inf,) * 4)
        raw, wide = np.empty((1, 4)), np.empty(1, np.int8)
        self._wide.solve(
            np.array([target], dtype=np.float64), np.array([pitch_row]), None, raw, wide, None
        )
        if wide[0] > IKStatus.SINGULAR:  # a row said JOINT_LIMIT of a target out of reach
            return annulus
        raw = raw[0]
        lower, upper = np.array(self.lower), np.array(self.upper)
        excess = np.maximum(lower - raw, raw - upper)
        j = int(np.argmax(excess))
        names = ("waist", "shoulder", "elbow", "wrist")
        return UnreachableTarget(
            target,
            f"every solution has a joint outside its limits; the paper's branch needs "
            f"{names[j]} = {math.degrees(raw[j]):.4f} deg, outside "
            f"[{math.degrees(lower[j]):.4f}, {math.degrees(upper[j]):.4f}] deg",
            joint=names[j],
            limit=(float(lower[j]), float(upper[j])),
        )


def _pitch(pitch: Any) -> float | FloatArray:
    """A finite float, or a finite float64 array of per-target pitches [rad]."""
    if isinstance(pitch, (int, float, np.generic)) or (
        isinstance(pitch, np.ndarray) and pitch.ndim == 0
    ):
        return as_float(pitch, "pitch")
    values = as_float_array(pitch, "pitch", finite=False)
    if values.ndim == 0:  # a real number of another type (a Fraction): a float, as any scalar
        return as_float(values, "pitch")
    check_finite(values, "pitch")
    return values


def _pitch_rows(pitch: float | FloatArray, batch: tuple[int, ...]) -> tuple[FloatArray, Any]:
    """The kernel's pitch operand (1 or n values) and the solution's pitch."""
    if type(pitch) is float:
        if pitch == 0.0 and not math.copysign(1.0, pitch) < 0:
            return _ZERO_PITCH, pitch
        return np.array([pitch]), pitch
    array = np.asarray(pitch)
    try:
        spread = np.broadcast_to(array, batch)
    except ValueError:
        raise ShapeError(
            "pitch", f"a float or a shape that broadcasts to {batch}", f"shape {array.shape}"
        ) from None
    rows = np.array(spread.reshape(-1))  # owned: the solution keeps it
    return (rows if rows.size else _ZERO_PITCH), sealed(rows.reshape(batch))


def _near_rows(q_near: Any, batch: tuple[int, ...]) -> FloatArray:
    """The kernel's q_near operand: 1 row for all, or one per target."""
    near = as_float_array(q_near, "q_near", last=4)
    if near.size == 4:
        return np.ascontiguousarray(near.reshape(1, 4))
    try:
        spread = np.broadcast_to(near, (*batch, 4))
    except ValueError:
        raise ShapeError(
            "q_near", f"a shape that broadcasts to {(*batch, 4)}", f"shape {near.shape}"
        ) from None
    return np.ascontiguousarray(spread.reshape(-1, 4))
