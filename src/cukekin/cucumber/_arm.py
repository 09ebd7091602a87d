"""The paper's 4-DOF cucumber-harvesting arm and its analytic IK."""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np

from .._core.kin import CucumberKernel
from .._errors import InvalidArgumentError
from .._typing import ArrayLike, FloatArray
from .._validate import as_flag, as_float, as_length, as_vector, describe, frozen
from ..ik._closed_form import ClosedFormIK
from ..ik._numeric import NumericIKResult, numeric_ik_on_arm
from ..model._arm import Arm, subclass_state
from ..model._dh import DHLink, DHTable
from ..model._ik_solution import CucumberIKSolution
from ..model._kinematics import Kinematics, batch_q
from ..model._units import check_length
from ._kinematics import cucumber_fk, cucumber_jacobian, cucumber_kernel, cucumber_position

__all__ = [
    "APPROACH_COLUMN",
    "DEFAULT_AMAX",
    "DEFAULT_LOWER",
    "DEFAULT_UPPER",
    "DEFAULT_VMAX",
    "JOINT_NAMES",
    "CucumberArm",
    "approach_column",
]

DEFAULT_VMAX = 0.5
"""[rad/s] The cucumber arm's joint velocity limit unless given: the paper states
none; half a radian per second is a gentle speed for a PVC arm."""

DEFAULT_AMAX = 1.0
"""[rad/s^2] The cucumber arm's joint acceleration limit unless given."""

_PITCH_KEEPING = frozen(
    np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, -1.0]])
)

APPROACH_COLUMN = 2
"""Column of a tool frame's rotation along which the tool approaches a target: the
tool's z axis, the flange normal of the usual D-H and URDF conventions (the
cucumber arm's is 0, its wrist link; :func:`approach_column`)."""

JOINT_NAMES = ("waist", "shoulder", "elbow", "wrist")
DEFAULT_LOWER = tuple(math.radians(v) for v in (-90.0, 0.0, -90.0, -90.0))
"""[rad] The paper's joint ranges (its Table 1)."""
DEFAULT_UPPER = tuple(math.radians(v) for v in (90.0, 90.0, 0.0, 90.0))


def _four(value: Any, name: str, rate: str = "") -> tuple[float, float, float, float]:
    """4 joint values [rad]; with ``rate`` (a unit), a positive limit or 4 of them."""
    what = f"a limit > 0 [{rate}] or 4 of them" if rate else "4 joint values [rad]"
    array = as_vector(value, name, 4, expected=what, broadcast=bool(rate))
    if rate and not (array > 0.0).all():
        raise InvalidArgumentError(name, what, repr(array.tolist()))
    a, b, c, d = (float(v) for v in array)
    return a, b, c, d


def _tool_positions(lengths: tuple[float, float, float, float], q: FloatArray) -> FloatArray:
    """Tool positions [m] of solver output ``q`` ``(..., 4)``: the residual's FK (NaN rows kept)."""
    return cucumber_position(lengths, q, name=None)


class CucumberArm(Arm):
    """The cucumber-harvesting arm of Zhang et al. (2009), standard D-H.

    =====  ===========  ====  ====  ==========
    link   alpha [deg]  a     d     joint
    =====  ===========  ====  ====  ==========
    1      90           0     l1    waist
    2      0            l2    0     shoulder
    3      0            l3    0     elbow
    4      -90          l4    0     wrist
    =====  ===========  ====  ====  ==========

    Args:
        l1: Base height [m] (default 0.270, reconstructed from the paper's
            experiment; see docs/paper.md).
        l2: Upper arm [m] (default 0.2846).
        l3: Forearm [m] (default 0.433).
        l4: Wrist to tool point [m] (default 0.1676).
        lower: Lower joint limits [rad], 4 values (default -90, 0, -90, -90 deg).
        upper: Upper joint limits [rad], 4 values (default 90, 90, 0, 90 deg).
        vmax: Joint velocity limits [rad/s], a scalar or 4 values
            (default :data:`DEFAULT_VMAX`).
        amax: Joint acceleration limits [rad/s^2], a scalar or 4 values
            (default :data:`DEFAULT_AMAX`).

    Raises:
        InvalidArgumentError: a length is not a number from 1e-6 m
            (``cukekin._validate.MIN_LENGTH``) to 10 m (longer is a unit slip:
            ``l4=200`` is millimetres), or a limit pair is empty.
    """

    _paper_gripper = True  # the checker's default end-effector is this arm's gripper
    _LIBRARY_STATE: ClassVar[frozenset[str]] = Arm._LIBRARY_STATE | {
        "_arguments",
        "_ik",
        "_kin",
        "_lengths",
        "_point",
    }

    def __init__(
        self,
        *,
        l1: float = 0.270,
        l2: float = 0.2846,
        l3: float = 0.433,
        l4: float = 0.1676,
        lower: Sequence[float] = DEFAULT_LOWER,
        upper: Sequence[float] = DEFAULT_UPPER,
        vmax: float | Sequence[float] = DEFAULT_VMAX,
        amax: float | Sequence[float] = DEFAULT_AMAX,
    ) -> None:
        lengths = tuple(
            check_length(as_length(v, n), n)
            for v, n in ((l1, "l1"), (l2, "l2"), (l3, "l3"), (l4, "l4"))
        )
        lo, hi = _four(lower, "lower"), _four(upper, "upper")
        vel, acc = _four(vmax, "vmax", "rad/s"), _four(amax, "amax", "rad/s^2")
        alphas = (math.pi / 2, 0.0, 0.0, -math.pi / 2)
        a = (0.0, lengths[1], lengths[2], lengths[3])
        d = (lengths[0], 0.0, 0.0, 0.0)
        links = tuple(
            DHLink(
                a=a[i],
                alpha=alphas[i],
                d=d[i],
                lower=lo[i],
                upper=hi[i],
                name=JOINT_NAMES[i],
                velocity=vel[i],
                acceleration=acc[i],
            )
            for i in range(4)
        )
        l1, l2, l3, l4 = lengths
        self._lengths = (l1, l2, l3, l4)  # before the kinematics: _choose_kinematics reads it
        super().__init__(DHTable(links), name="cucumber_arm")
        self._arguments: dict[str, Any] = {
            "l1": lengths[0],
            "l2": lengths[1],
            "l3": lengths[2],
            "l4": lengths[3],
            "lower": lo,
            "upper": hi,
            "vmax": vel,
            "amax": acc,
        }
        l1, l2, l3, l4 = lengths
        self._ik = ClosedFormIK(
            (l1, l2, l3, l4), lo, hi, functools.partial(_tool_positions, (l1, l2, l3, l4))
        )
        # ik's one-target path: one kernel call, of this arm's own solver; a subclass
        # that brings its own ik_solver gets every call forwarded to it instead.
        own = type(self).ik_solver is CucumberArm.ik_solver
        self._point = self._ik.solve_point if own else _no_point

    @property
    def approach_column(self) -> int:
        """0: the tool approaches along its x axis, the wrist link's direction."""
        return 0

    @property
    def arguments(self) -> dict[str, Any]:
        """The constructor's keyword arguments: ``CucumberArm(**arm.arguments)`` is this arm."""
        return dict(self._arguments)

    @property
    def lengths(self) -> tuple[float, float, float, float]:
        """``(l1, l2, l3, l4)`` [m]."""
        return self._lengths

    @property
    def ik_solver(self) -> ClosedFormIK:
        """The solver :meth:`ik` forwards to: the paper's closed form of this geometry."""
        return self._ik

    def _choose_kinematics(self) -> Kinematics:
        """The closed-form FK and Jacobian of the paper's arm, compiled."""
        kernel = cucumber_kernel(self._lengths)
        lengths = self._lengths
        return Kinematics(
            kernel.fk1,
            kernel.jacobian1,
            lambda q: batch_q(q, 4),
            functools.partial(cucumber_fk, lengths),
            functools.partial(cucumber_jacobian, lengths),
        )

    @functools.cached_property
    def _kin(self) -> CucumberKernel:
        """The compiled closed-form kernel of this arm's lengths (then an attribute)."""
        return cucumber_kernel(self.lengths)

    def tool_position(self, q: Any) -> FloatArray:
        """Tool-point positions in the base frame [m], shape ``(3,)`` or ``(..., 3)``.

        Args:
            q: Joint angles [rad], shape ``(4,)`` or ``(..., 4)``.
        """
        out: FloatArray | None = self._kin.position1(q)
        if out is None:
            out = cucumber_position(self.lengths, batch_q(q, 4))
        return out

    def ik(
        self,
        target: Any,
        *,
        pitch: float | ArrayLike = 0.0,
        q_near: Any = None,
        strict: bool = False,
        **options: Any,
    ) -> CucumberIKSolution:
        """Joint angles that put the tool point on ``target``: the paper's closed form.

        Forwards to :attr:`ik_solver` (:meth:`ClosedFormIK.solve
        <cukekin.ClosedFormIK.solve>` documents the branch choice and the base
        axis), which solves theta2 + theta3 + theta4 = ``pitch``. One target given
        plainly (3 floats in a list or tuple, or a float64 array of shape ``(3,)``)
        with a float pitch takes one kernel call; anything else goes straight to
        the batch kernel.

        Args:
            target: Tool positions in the base frame [m], shape ``(..., 3)``.
            pitch: The wrist pitch [rad], a float or one per target.
            q_near: None, or configurations [rad] broadcastable to ``(..., 4)``:
                the valid branch nearest it is chosen.
            strict: Raise for the first target not solved.
            **options: Numerical IK options: refused (the closed form takes none;
                None, and ``seed=0``, are accepted as "not given").

        Returns:
            A :class:`CucumberIKSolution` with per-target status, residual and
            pitch; ``q`` is NaN where not ok.

        Raises:
            ShapeError: ``target`` is not ``(..., 3)``, or ``pitch`` or
                ``q_near`` does not broadcast to the batch ``(...)``.
            InvalidArgumentError: ``target`` is not real numbers, ``pitch`` or
                ``q_near`` is not finite numbers, ``strict`` is not a bool, or a
                numerical option is set.
            UnreachableTarget: with ``strict``, for an unsolved target.
        """
        if type(strict) is not bool:
            strict = as_flag(strict, "strict")
        if q_near is None and not (strict or options):
            one = self._point(target, pitch)  # a plain target: one call (an exact int pitch too)
            if one is not None:
                return one
            if type(pitch) is int and -(1 << 53) <= pitch <= 1 << 53:
                pitch = float(pitch)  # exactly, as the one-target path takes it
        elif options:
            _refuse_options(options)
        return self.ik_solver.solve(target, pitch, q_near, strict=strict)

    @property
    def takes_pitch(self) -> bool:
        """True: :meth:`ik` holds the wrist pitch theta2 + theta3 + theta4."""
        return True

    @property
    def rate_basis(self) -> FloatArray:
        """The joint rates that keep the wrist constraint, shape ``(4, 3)``.

        Columns: the waist, the shoulder (the wrist turning back by as much)
        and the elbow (likewise): every ``dq = rate_basis @ u`` keeps
        theta2 + theta3 + theta4, so the wrist link stays at its pitch.
        """
        return _PITCH_KEEPING

    def pitch_of(self, q: Any) -> float:
        """The wrist pitch theta2 + theta3 + theta4 [rad] of one configuration.

        Args:
            q: Joint angles [rad], shape ``(4,)``.

        Returns:
            ``q[1] + q[2] + q[3]``.
        """
        values = self.check_q(q)
        return float(values[..., 1] + values[..., 2] + values[..., 3])

    def _summary_head(self) -> str:
        l1, l2, l3, l4 = self.lengths
        return (
            f"CucumberArm: the paper's 4 joints, l1..l4 = {l1!r}, {l2!r}, {l3!r}, {l4!r} m, "
            f"tool frame {self.tool_frame!r}"
        )

    def __repr__(self) -> str:
        l1, l2, l3, l4 = self.lengths
        return f"CucumberArm(l1={l1!r}, l2={l2!r}, l3={l3!r}, l4={l4!r})"

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle as the constructor's arguments.

        A subclass's instance rebuilds as that subclass (its ``__init__`` is not
        called), with its own attributes (those the library does not set).
        """
        cls = type(self)
        if cls is CucumberArm:
            return (_rebuild, (self._arguments,))
        return (_rebuild, (self._arguments, cls), subclass_state(self))

    def ik_all(self, target: Any, *, pitch: float | ArrayLike = 0.0) -> CucumberIKSolution:
        """Every branch of the closed form, each with its own status.

        Args:
            target: Tool positions in the base frame [m], shape ``(..., 3)``.
            pitch: theta2 + theta3 + theta4 [rad], a float or one per target.

        Returns:
            A :class:`CucumberIKSolution` with ``q`` of shape ``(..., 4, 4)`` (branch,
            joint), ``status`` of shape ``(..., 4)`` and ``target`` broadcast
            to ``(..., 4, 3)``; branch ``k`` is :data:`cukekin.IK_BRANCHES`
            ``[k]``.
        """
        return self.ik_solver.solve_all(target, pitch)

    def reachable(self, target: Any, *, pitch: float | ArrayLike = 0.0) -> Any:
        """Whether each target can be reached inside the joint limits.

        Args:
            target: Tool positions in the base frame [m], shape ``(..., 3)``.
            pitch: theta2 + theta3 + theta4 [rad].

        Returns:
            Booleans, shape ``(...)``.
        """
        return self.ik(target, pitch=pitch).ok

    def numeric_ik(self, target: Any, *, pitch: float = 0.0, **options: Any) -> NumericIKResult:
        """Numerical IK of one target, with the wrist constraint: the check of :meth:`ik`.

        The compiled Levenberg-Marquardt of :func:`cukekin.solve_ik` on the
        tool frame, with theta2 + theta3 + theta4 = pitch as an extra task row
        (for a batch: ``cukekin.solve_ik(arm, targets, equality=...)``).

        Args:
            target: Tool position in the base frame [m], shape ``(3,)``.
            pitch: theta2 + theta3 + theta4 [rad].
            **options: Passed to :func:`cukekin.numeric_ik` (``q0``,
                ``tolerance``, ``restarts``, ``seed``, ``strict``, ...).

        Returns:
            A :class:`NumericIKResult`.
        """
        pitch = as_float(pitch, "pitch")
        return numeric_ik_on_arm(
            self, target, equality=([[0.0, 1.0, 1.0, 1.0]], [pitch]), **options
        )


def _rebuild(arguments: dict[str, Any], cls: type[CucumberArm] = CucumberArm) -> CucumberArm:
    """The arm of pickled constructor arguments (:meth:`CucumberArm.__reduce__`), as ``cls``."""
    arm = cls.__new__(cls)
    CucumberArm.__init__(arm, **arguments)
    return arm


def _no_point(target: Any, pitch: Any) -> None:
    """The one-target path of an arm whose ``ik_solver`` is a subclass's: never taken."""
    return None


def _refuse_options(options: dict[str, Any]) -> None:
    """Refuse a numerical option given to the closed form (None and seed 0 are not given)."""
    for key, value in options.items():
        if value is None or (key == "seed" and _is_zero(value)):
            continue
        raise InvalidArgumentError(
            key,
            f"{'0' if key == 'seed' else 'None'}: the closed form takes no such option "
            "(numeric_ik runs the numerical IK)",
            repr(value),
        )


def _is_zero(value: Any) -> bool:
    """Whether ``value`` is the number 0 (a Python or numpy int or float, not a bool)."""
    return (
        isinstance(value, (int, float, np.integer, np.floating))
        and not isinstance(value, (bool, np.bool_))
        and value == 0
    )


def approach_column(arm: Arm) -> int:
    """Column of the arm's tool rotation along which its tool approaches a target.

    Args:
        arm: Any arm.

    Returns:
        0 for the cucumber arm (its wrist link, :attr:`CucumberArm.approach_column`),
        :data:`APPROACH_COLUMN` (2, the tool's z axis) for any other.

    Raises:
        InvalidArgumentError: ``arm`` is not an Arm.
    """
    if isinstance(arm, CucumberArm):
        return arm.approach_column
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "a cukekin.Arm", describe(arm))
    return APPROACH_COLUMN
