"""The paper's 4-DOF cucumber-harvesting arm and its analytic IK."""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError, UnreachableTarget
from .._kin_core import CucumberKernel
from .._typing import FloatArray
from .._validate import as_float, as_float_array
from ..ik import _closed_form
from ..ik._numeric import NumericIKResult, numeric_ik
from ..ik._solution import IKSolution, IKStatus, scalar_status
from ..model._arm import Arm
from ..model._dh import DHLink, DHTable
from ..model._kinematics import batch_q
from ..model._urdf import TOOL_FRAME
from ._kinematics import cucumber_fk, cucumber_jacobian, cucumber_kernel, cucumber_position

__all__ = [
    "DEFAULT_AMAX",
    "DEFAULT_LOWER",
    "DEFAULT_UPPER",
    "DEFAULT_VMAX",
    "JOINT_NAMES",
    "CucumberArm",
]

DEFAULT_VMAX = 0.5
"""[rad/s] The cucumber arm's joint velocity limit unless given: the paper states
none; half a radian per second is a gentle speed for a PVC arm."""

DEFAULT_AMAX = 1.0
"""[rad/s^2] The cucumber arm's joint acceleration limit unless given."""

JOINT_NAMES = ("waist", "shoulder", "elbow", "wrist")
DEFAULT_LOWER = tuple(math.radians(v) for v in (-90.0, 0.0, -90.0, -90.0))
"""[rad] The paper's joint ranges (its Table 1)."""
DEFAULT_UPPER = tuple(math.radians(v) for v in (90.0, 90.0, 0.0, 90.0))


def _four(value: Any, name: str, broadcast: bool = False) -> tuple[float, float, float, float]:
    if broadcast and np.ndim(value) == 0:
        value = [value] * 4
    array = as_float_array(value, name, last=4)
    if array.shape != (4,):
        what = "a scalar or 4 joint values" if broadcast else "4 joint values [rad]"
        raise InvalidArgumentError(name, what, f"shape {array.shape}")
    a, b, c, d = (float(v) for v in array)
    return a, b, c, d


_FLOAT64 = np.dtype(np.float64)


def _single_target(target: Any) -> tuple[FloatArray, list[float]] | None:
    """``(read-only array, [x, y, z])`` for one float64 target given plainly, else None.

    The fast path of :meth:`CucumberArm.ik`: a single solve costs a few
    microseconds, so it skips numpy's array machinery.
    """
    if type(target) is np.ndarray:
        if target.shape != (3,) or target.dtype is not _FLOAT64:
            return None
        point = target.view()
    elif (
        type(target) in (list, tuple) and len(target) == 3 and all(type(v) is float for v in target)
    ):
        point = np.array(target)
    else:
        return None
    point.setflags(write=False)
    return point, point.tolist()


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
        InvalidArgumentError: a length is not > 0, or a limit pair is empty.
    """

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
            as_float(v, n, positive=True)
            for v, n in ((l1, "l1"), (l2, "l2"), (l3, "l3"), (l4, "l4"))
        )
        lo, hi = _four(lower, "lower"), _four(upper, "upper")
        vel, acc = _four(vmax, "vmax", broadcast=True), _four(amax, "amax", broadcast=True)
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
        super().__init__(DHTable(links), name="cucumber_arm")
        self._geometry = _closed_form.Geometry(
            lengths[0], lengths[1], lengths[2], lengths[3], lo, hi
        )
        self._constants = _closed_form.constants(self._geometry)

    @property
    def lengths(self) -> tuple[float, float, float, float]:
        """``(l1, l2, l3, l4)`` [m]."""
        g = self._geometry
        return g.l1, g.l2, g.l3, g.l4

    def fk(self, q: Any) -> FloatArray:
        """Base-to-tool transform (the closed form, compiled).

        Args:
            q: Joint values [rad], shape ``(4,)`` or ``(..., 4)``.

        Returns:
            ``transform_tool_to_base``: shape ``(4, 4)`` or ``(..., 4, 4)``.
        """
        out: FloatArray | None = self._kin.fk1(q)  # a plain (4,) float64: ~0.3 us
        if out is None:
            out = cucumber_fk(self.lengths, batch_q(q, 4))
        return out

    def jacobian(self, q: Any) -> FloatArray:
        """Tool-point Jacobian in base-frame axes (the closed form, compiled).

        Args:
            q: Joint values [rad], shape ``(4,)`` or ``(..., 4)``.

        Returns:
            ``jacobian_world_aligned``: shape ``(6, 4)`` or ``(..., 6, 4)``,
            rows [v; w] in base-frame axes (Pinocchio's LOCAL_WORLD_ALIGNED).
        """
        out: FloatArray | None = self._kin.jacobian1(q)
        if out is None:
            out = cucumber_jacobian(self.lengths, batch_q(q, 4))
        return out

    def _batch_fk(self, q: FloatArray) -> FloatArray:
        return cucumber_fk(self.lengths, q)

    def _position(self, q: FloatArray) -> FloatArray:
        """Tool positions of solver output (already valid: no checks) [m]."""
        return cucumber_position(self.lengths, q)

    def _batch_jacobian(self, q: FloatArray) -> FloatArray:
        return cucumber_jacobian(self.lengths, q)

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

    def _solution(self, target: FloatArray, q: FloatArray, status: Any, pitch: float) -> IKSolution:
        return IKSolution(target, q, status, pitch, self._position)

    def ik(
        self,
        target: Any,
        *,
        pitch: float = 0.0,
        q_near: Any = None,
        strict: bool = False,
    ) -> IKSolution:
        """Joint angles that put the tool point at ``target``.

        Solves the paper's closed form with theta2 + theta3 + theta4 = pitch.
        Of the four branches (waist theta1 or theta1 + pi, elbow up or down)
        it returns, per target, the first inside the joint limits in the order
        of :data:`cukekin.IK_BRANCHES` (the paper's, elbow up, comes first),
        or with ``q_near`` the valid one nearest it (Euclidean in joint
        space). On the base axis (x = y = 0) theta1 is free: it is
        ``q_near[..., 0]`` clipped to the limits, else 0, and the status is
        ``SINGULAR``.

        Args:
            target: Tool positions in the base frame [m], shape ``(3,)`` or
                ``(..., 3)``. Non-finite rows get status ``NON_FINITE``.
            pitch: theta2 + theta3 + theta4 [rad]; 0 keeps the tool
                horizontal, > 0 tilts it upward.
            q_near: Current configuration(s) [rad], broadcastable to
                ``(..., 4)``, or None.
            strict: Raise :class:`UnreachableTarget` for the first target that
                has no solution, instead of reporting its status.

        Returns:
            An :class:`IKSolution`; ``q`` is NaN in the rows that are not ok.

        Raises:
            ShapeError: ``target`` is not ``(..., 3)`` or ``q_near`` does not
                broadcast.
            InvalidArgumentError: ``target`` is not real numbers, ``pitch`` is
                not a finite number.
            UnreachableTarget: with ``strict``, for an unsolved target.
        """
        if type(pitch) is not float or not math.isfinite(pitch):
            pitch = as_float(pitch, "pitch")
        near = self._near(q_near)
        single = _single_target(target)
        if single is not None and (near is None or near.shape == (4,)):
            point, (x, y, z) = single
            q_list, code = _closed_form.solve_one(
                self._constants, x, y, z, pitch, None if near is None else tuple(near.tolist())
            )
            q_one = np.array(q_list)
            q_one.setflags(write=False)
            solution = IKSolution._trusted(point, q_one, scalar_status(code), pitch, self._position)
        else:
            points = as_float_array(target, "target", last=3, finite=False)
            if near is not None:
                try:
                    np.broadcast_shapes(near.shape, (*points.shape[:-1], 4))
                except ValueError:
                    raise InvalidArgumentError(
                        "q_near",
                        f"a shape broadcastable to {(*points.shape[:-1], 4)}",
                        f"shape {near.shape}",
                    ) from None
            q, status = _closed_form.solve(self._geometry, points, pitch, near)
            solution = self._solution(points, q, status, pitch)
        if strict and not solution.all_ok:
            self._raise_unreachable(solution)
        return solution

    def ik_all(self, target: Any, *, pitch: float = 0.0) -> IKSolution:
        """Every branch of the closed form, each with its own status.

        Args:
            target: Tool positions in the base frame [m], shape ``(..., 3)``.
            pitch: theta2 + theta3 + theta4 [rad].

        Returns:
            An :class:`IKSolution` with ``q`` of shape ``(..., 4, 4)`` (branch,
            joint), ``status`` of shape ``(..., 4)`` and ``target`` broadcast
            to ``(..., 4, 3)``; branch ``k`` is :data:`cukekin.IK_BRANCHES`
            ``[k]``.
        """
        pitch = as_float(pitch, "pitch")
        points = as_float_array(target, "target", last=3, finite=False)
        q, status = _closed_form.solve_all(self._geometry, points, pitch)
        spread = np.broadcast_to(points[..., None, :], (*points.shape[:-1], 4, 3))
        return self._solution(spread, q, status, pitch)

    def reachable(self, target: Any, *, pitch: float = 0.0) -> Any:
        """Whether each target can be reached inside the joint limits.

        Args:
            target: Tool positions in the base frame [m], shape ``(..., 3)``.
            pitch: theta2 + theta3 + theta4 [rad].

        Returns:
            Booleans, shape ``(...)``.
        """
        return self.ik(target, pitch=pitch).ok

    def numeric_ik(self, target: Any, *, pitch: float = 0.0, **options: Any) -> NumericIKResult:
        """Numerical IK of one target on the Pinocchio model, with the wrist constraint.

        :func:`cukekin.numeric_ik` on the tool frame, with theta2 + theta3 +
        theta4 = pitch as an extra task row: the independent check of
        :meth:`ik`.

        Args:
            target: Tool position in the base frame [m], shape ``(3,)``.
            pitch: theta2 + theta3 + theta4 [rad].
            **options: Passed to :func:`cukekin.numeric_ik` (``q0``,
                ``tolerance``, ``restarts``, ``seed``, ``strict``, ...).

        Returns:
            A :class:`NumericIKResult`.
        """
        pitch = as_float(pitch, "pitch")
        return numeric_ik(
            self.model, target, TOOL_FRAME, equality=([[0.0, 1.0, 1.0, 1.0]], [pitch]), **options
        )

    def _near(self, q_near: Any) -> FloatArray | None:
        if q_near is None:
            return None
        return as_float_array(q_near, "q_near", last=4)

    def _raise_unreachable(self, solution: IKSolution) -> None:
        status = np.asarray(solution.status).reshape(-1)
        targets = np.asarray(solution.target).reshape(-1, 3)
        row = int(np.argmax(status > IKStatus.SINGULAR))
        code = IKStatus(int(status[row]))
        target = targets[row]
        if code == IKStatus.NON_FINITE:
            raise UnreachableTarget(target, "it is not finite")
        if code == IKStatus.OUT_OF_REACH:
            g = self._geometry
            raise UnreachableTarget(
                target,
                f"the wrist point is outside the annulus {abs(g.l2 - g.l3)!r} .. "
                f"{g.l2 + g.l3!r} m around the shoulder (pitch {solution.pitch!r} rad)",
            )
        # JOINT_LIMIT: name the joint that the paper's branch violates the most.
        raw = self._unclipped(target, solution.pitch)
        lower, upper = np.array(self._geometry.lower), np.array(self._geometry.upper)
        excess = np.maximum(lower - raw, raw - upper)
        j = int(np.argmax(excess))
        raise UnreachableTarget(
            target,
            f"every solution has a joint outside its limits; the paper's branch needs "
            f"{JOINT_NAMES[j]} = {math.degrees(raw[j]):.4f} deg, outside "
            f"[{math.degrees(lower[j]):.4f}, {math.degrees(upper[j]):.4f}] deg",
            joint=JOINT_NAMES[j],
            limit=(float(lower[j]), float(upper[j])),
        )

    def _unclipped(self, target: FloatArray, pitch: float) -> FloatArray:
        """The paper's branch without limits (for error messages)."""
        wide = self._geometry._replace(lower=(-math.inf,) * 4, upper=(math.inf,) * 4)
        x, y, z = (float(v) for v in target)
        q, _ = _closed_form.solve_one(_closed_form.constants(wide), x, y, z, pitch, None)
        return np.array(q)
