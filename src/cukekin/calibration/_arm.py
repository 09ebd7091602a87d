"""The cucumber arm on its calibrated D-H table: what :attr:`Calibration.arm` returns.

A :class:`~cukekin.CucumberArm` in every way a planner, a checker or the viewer
looks at (its gripper, the wrist pitch, the joint, velocity and acceleration
limits of the nominal arm), with the calibrated geometry: forward kinematics,
Jacobians, the URDF and the collision model are the calibrated table's, and the
IK is the nominal closed form refined by Newton on that table (the rigid model:
the instrument frame and the compliances are :meth:`Calibration.compensate`'s).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import FloatArray
from .._validate import describe
from ..cucumber._arm import CucumberArm
from ..model._arm import Arm, subclass_state
from ..model._dh import DHTable
from ..model._ik_solution import CucumberIKSolution
from ..model._kinematics import Kinematics, batch_q
from ._compensate import refine
from ._model import Parameters

__all__ = ["CalibratedCucumberArm", "CalibratedIK"]


class CalibratedIK:
    """The calibrated arm's IK solver: the nominal closed form, refined by Newton.

    Newton on the calibrated table from the nominal closed form's branches, to
    1e-9 m (:func:`cukekin.calibration._compensate.refine`); what
    :attr:`CalibratedCucumberArm.ik_solver` is.

    Args:
        nominal: The arm the calibration started from (its closed form seeds).
        params: The calibrated table's parameters.
        tool_position: The calibrated arm's tool positions [m] of joint angles
            ``(..., 4)``, for the residual.
    """

    __slots__ = ("_nominal", "_params", "_tool_position")

    closed_form = False
    """Whether the solver is a closed form: no (a closed form refined numerically)."""

    def __init__(
        self, nominal: CucumberArm, params: Parameters, tool_position: Callable[[Any], FloatArray]
    ) -> None:
        self._nominal = nominal
        self._params = params
        self._tool_position = tool_position

    @property
    def lengths(self) -> tuple[float, float, float, float]:
        """The nominal arm's ``(l1, l2, l3, l4)`` [m] (those of the seeding closed form)."""
        return self._nominal.lengths

    def solve(
        self, target: Any, pitch: Any = 0.0, q_near: Any = None, *, strict: bool = False
    ) -> CucumberIKSolution:
        """The nominal closed form's first branch inside the limits, refined.

        Args:
            target: Tool positions in the base frame [m], shape ``(..., 3)``.
            pitch: theta2 + theta3 + theta4 [rad] of the calibrated links, a float
                or one per target.
            q_near: None only (the first valid branch is refined).
            strict: Raise :class:`UnreachableTarget` for the first unsolved target.

        Returns:
            A :class:`CucumberIKSolution`.

        Raises:
            InvalidArgumentError: ``q_near`` is given.
            UnreachableTarget: with ``strict``, for an unsolved target.
        """
        if q_near is not None:
            raise InvalidArgumentError(
                "q_near",
                "None: the calibrated arm's IK refines the nominal closed form's first branch",
                describe(q_near),
            )
        seed = self._nominal.ik(target, pitch=pitch)  # validates target and pitch
        solution = self._refined(seed, np.asarray(seed.pitch, dtype=np.float64))
        if strict and not solution.all_ok:
            raise self._nominal.ik_solver.unreachable(solution)
        return solution

    def solve_all(self, target: Any, pitch: Any = 0.0) -> CucumberIKSolution:
        """Every branch of the nominal closed form, each refined on the calibrated table.

        Args:
            target: Tool positions in the base frame [m], shape ``(..., 3)``.
            pitch: theta2 + theta3 + theta4 [rad] of the calibrated links, a float
                or one per target.

        Returns:
            A :class:`CucumberIKSolution` with ``q`` of shape ``(..., 4, 4)``
            (branch, joint), ``status`` ``(..., 4)`` and ``target`` broadcast to
            ``(..., 4, 3)``; branch ``k`` is :data:`cukekin.IK_BRANCHES` ``[k]``.
        """
        seed = self._nominal.ik_all(target, pitch=pitch)
        per_branch = np.asarray(seed.pitch, dtype=np.float64)[..., None]  # (...) -> (..., 1)
        return self._refined(seed, per_branch)

    def _refined(self, seed: CucumberIKSolution, pitch: FloatArray) -> CucumberIKSolution:
        """``seed`` (a nominal solution, any shape) refined by Newton where it is solved.

        ``pitch`` broadcasts to the solution's rows (the targets' shape, and the
        branch axis of :meth:`solve_all`).
        """
        targets = np.asarray(seed.target, dtype=np.float64)
        shape = targets.shape[:-1]
        goal = targets.reshape(-1, 3)
        status = np.array(seed.status, dtype=np.int8).reshape(-1)
        pitches = np.broadcast_to(pitch, shape).reshape(-1)
        q = np.full((goal.shape[0], 4), np.nan)
        rows = np.flatnonzero(np.asarray(seed.ok).reshape(-1))
        guess = np.asarray(seed.q).reshape(-1, 4)[rows]
        refined, failed = refine(self._nominal, self._params, goal[rows], guess, pitches[rows])
        q[rows] = refined
        status[rows[failed >= 0]] = failed[failed >= 0]
        return CucumberIKSolution(
            targets, q.reshape(*shape, 4), status.reshape(shape), seed.pitch, self._tool_position
        )


def _no_point(target: Any, pitch: Any) -> None:
    """No one-target fast path: every target is refined."""
    return None


class CalibratedCucumberArm(CucumberArm):
    """A :class:`~cukekin.CucumberArm` whose geometry is a calibrated D-H table.

    Built by :attr:`cukekin.Calibration.arm`. FK, Jacobians, URDF and collision
    geometry come from ``table``; the limits from ``nominal``; :meth:`ik` and
    :meth:`ik_all` hold the wrist pitch on the calibrated links (its
    :attr:`ik_solver`, a :class:`CalibratedIK`: Newton from the nominal closed
    form's branches, to 1e-9 m). :attr:`lengths` are the nominal arm's (those of
    the closed form that seeds the IK). :meth:`ik` takes no ``q_near`` (it
    refines the first branch inside the limits).

    Args:
        nominal: The arm the calibration started from.
        table: The calibrated table, with ``nominal``'s limits.

    Raises:
        InvalidArgumentError: ``nominal`` is not a plain CucumberArm, or
            ``table`` is not a 4-link DHTable.
    """

    _LIBRARY_STATE: ClassVar[frozenset[str]] = CucumberArm._LIBRARY_STATE | {
        "_calibrated",
        "_nominal",
    }

    def __init__(self, nominal: CucumberArm, table: DHTable) -> None:
        if type(nominal) is not CucumberArm:
            raise InvalidArgumentError("nominal", "a CucumberArm", describe(nominal))
        if not isinstance(table, DHTable) or table.n != 4 or table.convention != "standard":
            raise InvalidArgumentError("table", "a standard D-H table of 4 links", describe(table))
        super().__init__(**nominal.arguments)  # the nominal lengths and limits
        Arm.__init__(self, _with_limits(table, nominal.dh), name="calibrated_arm")
        self._nominal = nominal
        params = Parameters.of_table(self.dh, np.eye(4))  # base frame, rigid
        self._calibrated = CalibratedIK(nominal, params, self.tool_position)
        self._point = _no_point

    @property
    def nominal(self) -> CucumberArm:
        """The nominal arm the calibration started from."""
        return self._nominal

    @property
    def ik_solver(self) -> CalibratedIK:  # type: ignore[override]
        """The solver :meth:`ik` forwards to: the nominal closed form, refined."""
        return self._calibrated

    def _choose_kinematics(self) -> Kinematics:
        """The calibrated table's compiled D-H product (not the nominal closed form)."""
        return Arm._choose_kinematics(self)

    def tool_position(self, q: Any) -> FloatArray:
        """Tool-point positions in the base frame [m], shape ``(3,)`` or ``(..., 3)``.

        Args:
            q: Joint angles [rad], shape ``(4,)`` or ``(..., 4)``.
        """
        out: FloatArray = np.array(Arm.fk(self, batch_q(q, 4))[..., :3, 3])
        return out

    def _summary_head(self) -> str:
        return (
            f"{self!r}: the paper's 4 joints on a calibrated D-H table, "
            f"tool frame {self.tool_frame!r}"
        )

    def __repr__(self) -> str:
        l1, l2, l3, l4 = self.lengths
        return f"CalibratedCucumberArm(nominal l1..l4 = {l1:.4g}, {l2:.4g}, {l3:.4g}, {l4:.4g} m)"

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle as the nominal arm and the calibrated table.

        A subclass's instance rebuilds as that subclass (its ``__init__`` is not
        called), with its own attributes (those the library does not set).
        """
        cls = type(self)
        if cls is CalibratedCucumberArm:
            return (CalibratedCucumberArm, (self._nominal, self.dh))
        return (_calibrated_as, (self._nominal, self.dh, cls), subclass_state(self))


def _calibrated_as(
    nominal: CucumberArm, table: DHTable, cls: type[CalibratedCucumberArm]
) -> CalibratedCucumberArm:
    """A pickled subclass instance of :class:`CalibratedCucumberArm`."""
    arm = cls.__new__(cls)
    CalibratedCucumberArm.__init__(arm, nominal, table)
    return arm


def _with_limits(table: DHTable, nominal: DHTable) -> DHTable:
    """``table`` with ``nominal``'s joint, velocity, effort and acceleration limits."""
    links = tuple(
        dataclasses.replace(
            link,
            lower=limit.lower,
            upper=limit.upper,
            velocity=limit.velocity,
            effort=limit.effort,
            acceleration=limit.acceleration,
        )
        for link, limit in zip(table.links, nominal.links, strict=True)
    )
    return DHTable(
        links, table.convention, table.transform_dh0_to_base, table.transform_tool_to_dhn
    )
