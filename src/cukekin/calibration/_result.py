"""The result of a calibration: the calibrated model, its parameters, residuals and uses."""

from __future__ import annotations

import dataclasses
import functools
import math
import os
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_int, as_transform, describe, frozen_copy
from ..cucumber._arm import CucumberArm
from ..model._arm import Arm
from ..model._dh import DHTable
from ..model._ik_solution import CucumberIKSolution
from ._arm import CalibratedCucumberArm
from ._json import load_calibration, save_calibration
from ._model import Parameters, deflected_torque, positions
from ._parameter import CalibrationParameter, unit_of

__all__ = ["Calibration", "CalibrationParameter", "Frame", "unit_of"]

Frame = Literal["base", "instrument"]
"""The frame of :meth:`Calibration.compensate`'s targets."""
_FRAMES = ("base", "instrument")


def _shown(unit: str) -> tuple[float, str, int]:
    """Factor, unit and decimals of an SI unit as :meth:`Calibration.summary` shows it."""
    if unit == "m":
        return 1e3, "mm", 4
    if unit == "rad":
        return 180.0 / math.pi, "deg", 4
    return 180.0 / math.pi, "deg/(N m)", 6


@dataclass(frozen=True, eq=False)
class Calibration:
    """A calibrated arm: D-H table, instrument frame, compliances, and how well they fit.

    Arrays are read-only copies. Build one with :func:`cukekin.calibrate` or
    :meth:`load`.

    Attributes:
        nominal: The nominal arm the calibration started from.
        table: The calibrated D-H table (joint zeros in ``theta``, the tool
            point in ``tool``).
        transform_base_to_instrument: Maps base coordinates to the instrument's,
            ``(4, 4)``.
        compliance: Joint compliances [rad/(N m)], ``(n,)``; zeros unless fitted.
        parameters: Every parameter with its value and standard error.
        q: The measured joint angles [rad], ``(N, n)``.
        positions: The measured tool positions, instrument frame [m], ``(N, 3)``.
        residuals: ``positions`` minus the calibrated model's [m], ``(N, 3)``.
        residuals_nominal: ``positions`` minus the nominal model's (in the
            best-fitting rigid frame) [m], ``(N, 3)``.
        condition: Condition number of the identified set's scaled Jacobian.
        rank: Numerical rank of all candidate parameters' scaled Jacobian.
        iterations: Levenberg-Marquardt iterations.
        compliant: Whether compliances were identified.
    """

    nominal: Arm
    table: DHTable
    transform_base_to_instrument: FloatArray
    compliance: FloatArray
    parameters: tuple[CalibrationParameter, ...]
    q: FloatArray
    positions: FloatArray
    residuals: FloatArray
    residuals_nominal: FloatArray
    condition: float
    rank: int
    iterations: int
    compliant: bool

    def __post_init__(self) -> None:
        if not isinstance(self.nominal, Arm):
            raise InvalidArgumentError("nominal", "an Arm", describe(self.nominal))
        if not isinstance(self.table, DHTable) or self.table.n != self.nominal.n:
            raise InvalidArgumentError(
                "table", f"a DHTable of {self.nominal.n} links", describe(self.table)
            )
        n = self.table.n
        frame = frozen_copy(
            as_transform(self.transform_base_to_instrument, "transform_base_to_instrument")
        )
        object.__setattr__(self, "transform_base_to_instrument", frame)
        compliance = frozen_copy(as_float_array(self.compliance, "compliance"))
        if compliance.shape != (n,):
            raise ShapeError("compliance", f"shape ({n},)", f"shape {compliance.shape}")
        object.__setattr__(self, "compliance", compliance)
        q = frozen_copy(as_float_array(self.q, "q", last=n))
        count = q.shape[0]
        object.__setattr__(self, "q", q)
        for name in ("positions", "residuals", "residuals_nominal"):
            array = frozen_copy(as_float_array(getattr(self, name), name, last=3))
            if array.shape != (count, 3):
                raise ShapeError(name, f"shape ({count}, 3) like q", f"shape {array.shape}")
            object.__setattr__(self, name, array)
        object.__setattr__(self, "parameters", tuple(self.parameters))
        condition = self.condition
        if not (isinstance(condition, float) and condition == math.inf):
            condition = as_float(condition, "condition", minimum=1.0)
        object.__setattr__(self, "condition", float(condition))
        object.__setattr__(self, "rank", as_int(self.rank, "rank", minimum=0))
        object.__setattr__(self, "iterations", as_int(self.iterations, "iterations", minimum=0))
        if not isinstance(self.compliant, (bool, np.bool_)):
            raise InvalidArgumentError("compliant", "True or False", describe(self.compliant))
        object.__setattr__(self, "compliant", bool(self.compliant))

    @property
    def rms(self) -> float:
        """RMS distance between measured and calibrated positions [m]."""
        return float(np.sqrt(np.mean(np.sum(self.residuals**2, axis=1))))

    @property
    def rms_nominal(self) -> float:
        """RMS distance between measured and nominal positions [m] (before calibration)."""
        return float(np.sqrt(np.mean(np.sum(self.residuals_nominal**2, axis=1))))

    @property
    def identified(self) -> tuple[str, ...]:
        """Names of the identified parameters."""
        return tuple(p.name for p in self.parameters if p.identified)

    @property
    def fixed(self) -> tuple[str, ...]:
        """Names of the parameters kept at their nominal values (not identifiable)."""
        return tuple(p.name for p in self.parameters if not p.identified)

    def parameter(self, name: str) -> CalibrationParameter:
        """The parameter called ``name``.

        Raises:
            InvalidArgumentError: no parameter has that name (the message lists them).
        """
        if isinstance(name, str):
            for p in self.parameters:
                if p.name == name:
                    return p
        raise InvalidArgumentError(
            "name", f"one of {[p.name for p in self.parameters]}", describe(name)
        )

    @functools.cached_property
    def arm(self) -> Arm:
        """The calibrated arm (rigid: the compliance and the instrument frame are not in it).

        For a calibration of a :class:`CucumberArm`, a
        :class:`~cukekin.CalibratedCucumberArm`: a ``CucumberArm`` (the
        gripper, the wrist pitch, planning) on the calibrated table, with the
        nominal arm's joint, velocity and acceleration limits; otherwise an
        :class:`Arm` on the calibrated table, with the table's limits.
        """
        if type(self.nominal) is CucumberArm:
            return CalibratedCucumberArm(self.nominal, self.table)
        return Arm(self.table, name="calibrated_arm")

    def __repr__(self) -> str:
        """One line: the arm, the data, what was identified and the RMS before and after."""
        return (
            f"Calibration({type(self.nominal).__name__}, {self.q.shape[0]} measurements, "
            f"{len(self.identified)} of {len(self.parameters)} parameters identified, "
            f"RMS {self.rms_nominal * 1e3:.4g} -> {self.rms * 1e3:.4g} mm"
            f"{', compliant' if self.compliant else ''})"
        )

    def __str__(self) -> str:
        return self.summary()

    def summary(self) -> str:
        """The detail: every identified parameter with its standard error, in mm and deg.

        Returns:
            Lines of text: the data (measurements and distinct configurations),
            the condition number, a table of the identified parameters (nominal,
            calibrated, change, standard error, unit), the fixed ones, the
            RMS before and after, and what the standard errors assume.
        """
        count = self.q.shape[0]
        distinct = int(np.unique(self.q, axis=0).shape[0])
        lines = [
            repr(self),
            f"{count} measurements at {distinct} distinct configurations; condition "
            f"{self.condition:.3g}, rank {self.rank}, {self.iterations} iterations",
            f"{'parameter':<10} {'nominal':>12} {'calibrated':>12} {'change':>10} "
            f"{'std error':>10}  unit",
        ]
        for p in self.parameters:
            if not p.identified:
                continue
            factor, unit, k = _shown(p.unit)
            lines.append(
                f"{p.name:<10} {p.nominal * factor:12.{k}f} {p.value * factor:12.{k}f} "
                f"{p.change * factor:+10.{k}f} {p.standard_error * factor:10.{k}f}  {unit}"
            )
        lines.append(f"fixed (not identifiable from these data): {', '.join(self.fixed) or '-'}")
        lines.append(
            f"RMS before: {self.rms_nominal * 1e3:.4f} mm   after: {self.rms * 1e3:.4f} mm"
        )
        lines.append(
            "(standard errors: the residuals' noise, every row an independent reading, the "
            "model the arm's; docs/calibration.md)"
        )
        return "\n".join(lines)

    def _model(self) -> Parameters:
        params = Parameters.of_table(self.table, self.transform_base_to_instrument)
        return dataclasses.replace(params, compliance=np.array(self.compliance))

    def predict(self, q: ArrayLike) -> FloatArray:
        """Tool positions the calibrated (compliant) model predicts, instrument frame.

        Args:
            q: Joint angles as the encoders read them [rad], ``(n,)`` or ``(..., n)``.

        Returns:
            Positions [m], ``(3,)`` or ``(..., 3)``.
        """
        angles = self.nominal.check_q(q, "q")
        flat = angles.reshape(-1, self.table.n)
        params = self._model()
        if self.compliance.any():
            torque = deflected_torque(self.nominal, params, flat)
        else:
            torque = np.zeros_like(flat)
        out = positions(params, self.table.transform_dh0_to_base, flat, torque)
        result: FloatArray = out.reshape(*angles.shape[:-1], 3)
        return result

    def compensate(
        self, targets: ArrayLike, *, frame: Frame | None = None, pitch: float = 0.0
    ) -> CucumberIKSolution:
        """Commanded angles that put the real tool on targets, in the frame named by ``frame``.

        Newton on the calibrated, compliant model, started from the paper's
        closed form on the nominal arm, with the wrist constraint
        theta2 + theta3 + theta4 = ``pitch`` on the angles the links really
        take (zero errors and deflection included). Needs a calibration of a
        :class:`CucumberArm`.

        Args:
            targets: Tool targets [m], ``(3,)`` or ``(..., 3)``, in ``frame``;
                rows with NaN get status ``NON_FINITE``.
            frame: The frame of ``targets``, no default: ``"base"`` (the arm's
                base frame, as :meth:`Arm.ik` takes them) or ``"instrument"``
                (the measuring instrument's, as the calibration's positions).
            pitch: theta2 + theta3 + theta4 [rad]; 0: the wrist level.

        Returns:
            A :class:`CucumberIKSolution` whose ``target`` is the given one (in
            ``frame``) and whose ``residual`` is the calibrated model's, in that
            frame; ``q`` NaN and a status other than OK where not solved
            (``OUT_OF_REACH``, ``JOINT_LIMIT``: the commanded angles would leave
            the limits).

        Raises:
            InvalidArgumentError: ``frame`` is not given or not one of the two;
                the nominal arm is not a CucumberArm; ``pitch`` is not a finite
                number.
            ShapeError: ``targets`` is not ``(..., 3)``.
        """
        from ._compensate import solve

        if not isinstance(frame, str) or frame not in _FRAMES:
            raise InvalidArgumentError(
                "frame",
                "the frame of the targets, 'base' (the arm's base, as Arm.ik takes them) or "
                "'instrument' (the measuring instrument's, as the calibration's positions)",
                describe(frame),
            )
        if not (isinstance(self.nominal, CucumberArm) and self.nominal.ik_solver.closed_form):
            raise InvalidArgumentError(
                "nominal",
                "a calibration of a CucumberArm (its closed form seeds the solve)",
                describe(self.nominal),
            )
        angle = as_float(pitch, "pitch")
        points = np.array(as_float_array(targets, "targets", last=3, finite=False))
        flat = points.reshape(-1, 3)
        moved = self.transform_base_to_instrument
        predict = self.predict
        if frame == "base":
            with np.errstate(over="ignore", invalid="ignore"):  # huge targets: out of reach
                flat = flat @ moved[:3, :3].T + moved[:3, 3]
            predict = self._predict_in_base
        q, status = solve(self.nominal, self._model(), flat, angle)
        shape = points.shape[:-1]
        return CucumberIKSolution(
            points, q.reshape(*shape, 4), status.reshape(shape), angle, predict
        )

    def _predict_in_base(self, q: ArrayLike) -> FloatArray:
        """:meth:`predict` in the arm's base frame [m]."""
        moved = self.transform_base_to_instrument
        out: FloatArray = (self.predict(q) - moved[:3, 3]) @ moved[:3, :3]
        return out

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the calibration as JSON (SI units; :meth:`load` reads it back).

        Args:
            path: File to write.
        """
        fields = {field.name: getattr(self, field.name) for field in dataclasses.fields(self)}
        save_calibration({**fields, "rms": self.rms}, path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Calibration:
        """Read a calibration :meth:`save` wrote.

        Args:
            path: The JSON file.

        Returns:
            The :class:`Calibration`.

        Raises:
            InvalidArgumentError: the file cannot be read or is not a calibration.
        """
        return load_calibration(path, cls)
