"""Batched numerical IK of any arm, in the compiled core: Python validates, C++ solves.

Levenberg-Marquardt on the weighted error ``r(q) = [p(q) - p_goal; log3(R_goal^T R(q))]``
(position in base axes [m], rotation in tool axes [rad]). Each iteration solves
``(J^T W J + lambda I) dq = -J^T W r`` by Eigen's LDLT with ``lambda = damping +
mu |r|_W^2``: the floor ``damping`` keeps the matrix positive definite whatever
the Jacobian's rank. A step is projected onto the joint limits, and joints on a
limit that the step pushes outward are held there, except that a revolute joint
whose limits span a turn or more (the UR5's +-2 pi; no mimic joint or equality row
reading it) that a step takes past a limit goes a turn back inside them (as many
turns as a long step needs): the same pose. A step that does not lower the error
grows ``mu`` (Nielsen's rule), and a start that stalls (two accepted steps in a
row that lower the squared error by less than 10 %, or ``mu`` past 1e8) gives way
to the next.

The starts: ``q_near`` when given; then the configurations of the seed bank
(``IKOptions.seed_bank`` of them, sampled inside the limits within 1e3 of the
neutral configuration, once per arm, ``seed`` and size, with their tool poses)
whose poses are nearest the target, nearest first, up to 16 starts
(src/core/pinocchio/seed_bank.hpp), except that after a start that ends resting on
a joint's limit the picks with that joint within a quarter of its range of the same
value go last; then random ones (uniform inside the limits).
Every start is a function of ``seed``, the bank and the target's values only: a
target alone and in a batch, on one thread or many, get the same answer. With
``seed_bank=0`` the first start is the neutral configuration (clamped) and every
restart random.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import pinocchio as pin

from .._errors import IKNotConverged, InvalidArgumentError, ShapeError
from .._typing import FloatArray
from .._validate import (
    MAX_ELEMENTS,
    as_flag,
    as_float_array,
    check_rotations,
    describe,
    out_of_memory,
    refuse_beyond_memory,
    result_array,
    sealed,
    size_of,
)
from ._arm import Arm
from ._ik_options import (
    IK_DEFAULTS,
    MAX_IK_TOLERANCE,
    MAX_SEED_BANK_BYTES,
    MAX_WEIGHT_RATIO,
    IKOptions,
    most_seed_bank,
    seed_bank_entry_bytes,
)
from ._ik_solution import IKSolution, IKStatus

__all__ = [
    "IK_DEFAULTS",
    "MAX_IK_JOINTS",
    "MAX_IK_TOLERANCE",
    "MAX_WEIGHT_RATIO",
    "NumericIK",
    "NumericIKSolution",
    "solve_ik",
]

MAX_IK_JOINTS = 128
"""The most configuration entries (``arm.n``) the numerical IK takes: its memory grows
about cubically with the chain (400 joints take 2 GB for one call)."""


def _per_target(
    value: Any,
    name: str,
    shape: tuple[int, ...],
    *,
    unsolved: np.ndarray | None = None,
    integer: bool = False,
) -> np.ndarray:
    """A sealed copy of one value per target: counts >= 0, or errors >= 0.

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
        return sealed(np.asarray(values, dtype=np.int32))
    nan = np.isnan(values)
    if (values < 0.0).any() or (nan.any() and (unsolved is None or (nan & ~unsolved).any())):
        raise InvalidArgumentError(
            name, "error norms >= 0 (inf allowed; NaN only where not ok)", describe(value)
        )
    return sealed(values)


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
        result: FloatArray = sealed(np.where(self.ok, self._error, np.nan))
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


def _targets(target: Any, n: int, near: int = 0) -> tuple[FloatArray, bool]:
    """``(targets, is_pose)``: positions ``(..., 3)`` or poses ``(..., 4, 4)``, copied.

    A batch whose ``n`` joint values per target would exceed ``MAX_ELEMENTS`` is refused
    before the copy (a broadcast view passes the input's cap with up to 128 / 3 as many
    joint values), and one this machine cannot hold gets our error, not numpy's
    (``near``: [bytes] per target of the seeds' copy).
    """
    if isinstance(target, pin.SE3):
        return np.array(target.homogeneous, dtype=np.float64), True
    if isinstance(target, (list, tuple)) and target and all(isinstance(t, pin.SE3) for t in target):
        return np.array([t.homogeneous for t in target], dtype=np.float64), True
    want = "positions (..., 3), poses (..., 4, 4) or pinocchio.SE3"
    view = as_float_array(target, "target", finite=False, expected=want)
    each = 16 if view.ndim >= 2 and view.shape[-2:] == (4, 4) else 3
    rows = view.size // each if view.ndim else 1
    if rows * n > MAX_ELEMENTS:
        raise InvalidArgumentError(
            "target",
            f"a batch whose result fits in {MAX_ELEMENTS} numbers",
            f"{rows} targets of {n} joint values ({rows * n} numbers)",
        )
    # The copy, the joint values, the residuals and three small per-target arrays, and the
    # solution's sealed copies of them; the rotations' check (poses) and the solution's
    # views take about one copy more (tracemalloc's peak, tests/test_validate.py); and a
    # q_near of one row per target, copied (``near``).
    kernel = 8 * (each + n + 1) + 9
    refuse_beyond_memory("target", rows * (2 * kernel + 8 * each + 16 + near), (rows, n))
    try:
        array = np.array(view)
    except MemoryError:
        raise out_of_memory("target", (rows, n)) from None
    if array.ndim >= 2 and array.shape[-2:] == (4, 4):
        source = target.dtype if isinstance(target, np.ndarray) else np.float64
        check_rotations(array, "target", source)
        return array, True
    if array.ndim >= 1 and array.shape[-1] == 3:
        return array, False
    raise ShapeError("target", want, f"shape {array.shape}")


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


def _equality(arm: Arm, options: IKOptions) -> tuple[FloatArray, FloatArray]:
    """The kernel's equality operands: ``options.equality`` checked against the arm."""
    nv = arm.nv
    if options.equality is None:
        return np.zeros((0, nv)), np.zeros(0)
    a, b = options.equality
    expected = f"(A, b) of shapes (k, {nv}) and (k,), k <= 64, on a model with nq == nv"
    if a.shape[1] != nv:
        raise ShapeError("equality", expected, f"shapes {a.shape} and {b.shape}")
    if arm.n != nv:
        raise InvalidArgumentError("equality", expected, f"a model with nq = {arm.n}, nv = {nv}")
    return np.ascontiguousarray(a), np.ascontiguousarray(b)


class NumericIK:
    """The numerical IK of an arm's tool frame, with its options bound once.

    Levenberg-Marquardt in the compiled core (the module docstring), over any
    batch of targets. The options are checked against the arm and turned into the
    core's option struct when the solver is made, so a solve passes only arrays.
    What :meth:`cukekin.Arm.ik` runs on every arm but the cucumber arm.

    Args:
        arm: The arm (any :class:`cukekin.Arm`).
        options: The options; None: the defaults (:data:`IK_DEFAULTS`).

    Raises:
        InvalidArgumentError: ``arm`` is not an Arm, or has more than
            :data:`MAX_IK_JOINTS` configuration entries (the numerical IK's memory
            grows cubically); ``options`` is not an :class:`IKOptions`; its
            ``equality`` needs a model with nq == nv; its ``seed_bank`` would take
            more than :data:`MAX_SEED_BANK_BYTES` on this arm.
        ShapeError: ``options.equality``'s ``A`` is not ``nv`` columns wide.

    Example:
        >>> import cukekin
        >>> arm = cukekin.Arm(cukekin.CucumberArm().dh)
        >>> solver = cukekin.NumericIK(arm, cukekin.IKOptions(restarts=5))
        >>> bool(solver.solve([0.7, 0.2, 0.67]).all_ok)
        True
    """

    __slots__ = ("_arm", "_core", "_eq", "_options", "_pose_core")

    closed_form = False
    """Whether the solver is a closed form (exact, each target on its own): no."""

    def __init__(self, arm: Arm, options: IKOptions | None = None) -> None:
        if not isinstance(arm, Arm):
            raise InvalidArgumentError("arm", "a cukekin.Arm (or CucumberArm)", describe(arm))
        if arm.n > MAX_IK_JOINTS:
            raise InvalidArgumentError(
                "arm",
                f"an arm of at most {MAX_IK_JOINTS} joint coordinates for the numerical IK "
                "(its memory grows cubically with the chain)",
                f"{arm.n} coordinates",
            )
        if options is None:
            options = _DEFAULT_OPTIONS
        elif not isinstance(options, IKOptions):
            raise InvalidArgumentError("options", "a cukekin.IKOptions", describe(options))
        most = most_seed_bank(arm.n)
        if options.seed_bank > most:
            raise InvalidArgumentError(
                "seed_bank",
                f"at most {most} configurations on an arm of {arm.n} joint coordinates "
                f"(a bank takes at most {MAX_SEED_BANK_BYTES} bytes, "
                f"{seed_bank_entry_bytes(arm.n)} an entry)",
                str(options.seed_bank),
            )
        self._arm = arm
        self._options = options
        self._eq = _equality(arm, options)
        self._core = options.core(False) if options.weights.shape == (6,) else None
        self._pose_core: Any = None

    @property
    def arm(self) -> Arm:
        """The arm whose tool frame is solved for."""
        return self._arm

    @property
    def options(self) -> IKOptions:
        """The options bound to this solver."""
        return self._options

    def replace(self, **changes: Any) -> NumericIK:
        """This solver with some options changed (:meth:`IKOptions.replace`).

        Args:
            **changes: Option names and their new values.

        Returns:
            A new :class:`NumericIK` on the same arm.
        """
        return NumericIK(self._arm, self._options.replace(**changes))

    def _core_options(self, pose: bool) -> Any:
        """The bound C++ options for position or pose targets (made once each)."""
        if pose:
            if self._pose_core is None:
                self._pose_core = self._options.core(True)
            return self._pose_core
        if self._core is None:
            self._core = self._options.core(False)
        return self._core

    def solve(self, target: Any, *, q_near: Any = None, strict: bool = False) -> NumericIKSolution:
        """Configurations that put the arm's tool frame on each target.

        Args:
            target: Tool positions in the base frame [m], shape ``(..., 3)``; tool
                poses (``transform_tool_to_base``), shape ``(..., 4, 4)``; a
                ``pinocchio.SE3`` or a list of them. Non-finite rows get status
                ``NON_FINITE``.
            q_near: First start(s) [rad], broadcastable to ``(..., n)``, finite (it
                may lie outside the joint limits: it is only where the search
                starts, and every ok row is inside the limits); when None, the seed
                bank's configuration whose pose is nearest the target (the model's
                neutral configuration, clamped into the limits, with
                ``seed_bank=0``). Given, an ok row's joints whose limits span a
                turn or more (a revolute joint that nothing else reads) come back
                as the turn of the solution nearest it inside the limits (the
                same pose, to the angle's rounding): a restart can end a turn away.
            strict: Raise :class:`IKNotConverged` (an :class:`UnreachableTarget`)
                if any target is not solved.

        Returns:
            A :class:`NumericIKSolution`: per target ``q`` (NaN where not ok),
            status and the residual; every ok row is inside the limits. The
            statuses: ``OK``; ``OUT_OF_REACH``, the budget was spent without
            reaching the tolerance, or (no iteration spent) the target's position
            lies beyond the chain's reach bound; ``JOINT_LIMIT``, the budget was
            spent, with the best start ending on a joint limit (not of a joint whose
            limits span a turn: they hold no pose of its); ``NON_FINITE``, the
            target holds NaN or an infinity. Ctrl-C stops a batch within about
            10 ms and raises ``KeyboardInterrupt``.

        Raises:
            ShapeError: ``target`` or ``q_near`` has a wrong shape, or 3 weights
                were given for pose targets.
            InvalidArgumentError: a bad target (a non-rigid transform, not numbers),
                or one whose joint values would exceed ``MAX_ELEMENTS`` numbers or
                this machine's memory; ``strict`` is not a bool.
            NonFiniteError: ``q_near`` holds NaN or an infinity.
            IKNotConverged: with ``strict``, when a target was not solved.
        """
        if type(strict) is not bool:
            strict = as_flag(strict, "strict")
        arm = self._arm
        per_row_seeds = q_near is not None and size_of(q_near) > arm.n
        targets, pose = _targets(target, arm.n, 8 * arm.n if per_row_seeds else 0)
        batch = targets.shape[:-2] if pose else targets.shape[:-1]
        core = self._core_options(pose)
        seeds = _seeds(arm, q_near, batch)
        eq_a, eq_b = self._eq
        flat = np.ascontiguousarray(targets.reshape(-1, 16 if pose else 3))
        rows = flat.shape[0]
        # The joint values' cap (MAX_ELEMENTS): n per target, up to 128 per 3 numbers given.
        q = result_array((rows, arm.n), "target")
        try:
            status = np.empty(rows, np.int8)
            error = np.empty(rows)
            iterations = np.empty(rows, np.int32)
            attempts = np.empty(rows, np.int32)
        except MemoryError:
            raise out_of_memory("target", (rows, arm.n)) from None
        arm.core.ik(
            arm.tool_frame_id, flat, pose, seeds, core, eq_a, eq_b, q, status, error,
            iterations, attempts,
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

    def __repr__(self) -> str:
        return f"NumericIK({self._arm!r}, {self._options!r})"

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle as the arm and the options (the C++ structs are made again)."""
        return (NumericIK, (self._arm, self._options))


_DEFAULT_OPTIONS = IKOptions()


def solve_ik(
    arm: Arm, target: Any, *, q_near: Any = None, strict: bool = False, **options: Any
) -> NumericIKSolution:
    """Configurations that put the arm's tool frame on each target (:class:`NumericIK`).

    ``solve_ik(arm, target, **options)`` is
    ``NumericIK(arm, IKOptions(**options)).solve(target, q_near=q_near, strict=strict)``:
    the options are :class:`IKOptions`' fields (``weights``, ``equality``,
    ``tolerance``, ``damping``, ``max_iterations``, ``restarts``, ``seed``,
    ``seed_bank``), each None for its default (:data:`IK_DEFAULTS`).

    Args:
        arm: The arm.
        target: Tool positions in the base frame [m], shape ``(..., 3)``; tool
            poses (``transform_tool_to_base``), shape ``(..., 4, 4)``; a
            ``pinocchio.SE3`` or a list of them.
        q_near: First start(s) [rad], broadcastable to ``(..., n)``
            (:meth:`NumericIK.solve`).
        strict: Raise :class:`IKNotConverged` if any target is not solved.
        **options: :class:`IKOptions` fields.

    Returns:
        A :class:`NumericIKSolution` (:meth:`NumericIK.solve`).

    Raises:
        ShapeError: ``target``, ``q_near``, ``weights`` or ``equality`` has a
            wrong shape.
        InvalidArgumentError: a bad value or an unknown option name, the argument
            named; ``arm`` with more than :data:`MAX_IK_JOINTS` configuration
            entries (the numerical IK's memory grows cubically).
        NonFiniteError: ``q_near`` holds NaN or an infinity.
        IKNotConverged: with ``strict``, when a target was not solved.
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "a cukekin.Arm (or CucumberArm)", describe(arm))
    solver = NumericIK(arm, IKOptions.of(options) if options else None)
    return solver.solve(target, q_near=q_near, strict=strict)
