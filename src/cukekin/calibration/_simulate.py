"""A simulated real arm: what a calibration is rehearsed and tested on.

The "real" arm is the nominal D-H table with every parameter perturbed, joints
that deflect under gravity, a tool point off its nominal place, and an
instrument somewhere in the room. Its tool positions come from Pinocchio on
the perturbed URDF (not from the calibration's own D-H product), its gravity
torques from that URDF's masses at the deflected configuration.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_int, as_transform, frozen_copy
from ..model._arm import Arm
from ..model._dh import DHTable
from ._fit import require_dh_arm
from ._model import exp_rotation, gravity_torque

__all__ = ["DEFAULT_COMPLIANCE", "SimulatedArm"]

DEFAULT_COMPLIANCE = (0.0, 1.5e-3, 2.0e-3, 4.0e-3)
"""[rad/(N m)] Joint compliances of the simulated PVC arm: under its own weight
(a few N m at the shoulder) the shoulder and elbow sag by about 0.3-0.6 deg,
several millimetres at the tool, the size of error the paper reports."""


@dataclass(frozen=True, eq=False)
class SimulatedArm:
    """A "real" arm to measure: perturbed geometry, compliant joints, an instrument frame.

    Attributes:
        table: The real D-H table (every parameter off its nominal value).
        compliance: Joint compliances [rad/(N m)], ``(n,)``.
        transform_base_to_instrument: Where the instrument stands, ``(4, 4)``.
    """

    table: DHTable
    compliance: FloatArray
    transform_base_to_instrument: FloatArray

    def __post_init__(self) -> None:
        if not isinstance(self.table, DHTable):
            raise InvalidArgumentError("table", "a DHTable", repr(self.table))
        compliance = frozen_copy(as_float_array(self.compliance, "compliance"))
        if compliance.shape != (self.table.n,):
            raise ShapeError("compliance", f"shape ({self.table.n},)", f"{compliance.shape}")
        if not ((compliance >= 0.0) & (compliance <= 1.0)).all():
            raise InvalidArgumentError(
                "compliance", "compliances from 0 to 1 rad/(N m)", repr(compliance.tolist())
            )
        object.__setattr__(self, "compliance", compliance)
        frame = frozen_copy(
            as_transform(self.transform_base_to_instrument, "transform_base_to_instrument")
        )
        object.__setattr__(self, "transform_base_to_instrument", frame)
        object.__setattr__(self, "_arm", Arm(self.table, name="real_arm"))

    @classmethod
    def perturbed(
        cls,
        arm: Arm,
        *,
        length_error: float = 2e-3,
        angle_error: float = math.radians(0.3),
        tool_error: float = 2e-3,
        compliance: ArrayLike | None = DEFAULT_COMPLIANCE,
        seed: int = 0,
    ) -> SimulatedArm:
        """A real arm near ``arm``: every D-H parameter and the tool point perturbed.

        Args:
            arm: The nominal arm (a D-H arm).
            length_error: Standard deviation of the ``a`` and ``d`` errors [m], 0 to 1.
            angle_error: Standard deviation of the ``theta`` and ``alpha`` errors
                [rad], 0 to pi.
            tool_error: Standard deviation of each tool-point coordinate's error
                [m], 0 to 1.
            compliance: Joint compliances [rad/(N m)], ``(n,)``, each 0 to 1;
                None: rigid.
            seed: Seed of the errors and of the instrument's place.

        Returns:
            The :class:`SimulatedArm`, its instrument 1.5-2.5 m from the base,
            turned about every axis.
        """
        arm = require_dh_arm(arm)
        lengths = as_float(length_error, "length_error", minimum=0.0, maximum=1.0, unit="m")
        angles = as_float(angle_error, "angle_error", minimum=0.0, maximum=math.pi, unit="rad")
        tool_sd = as_float(tool_error, "tool_error", minimum=0.0, maximum=1.0, unit="m")
        lengths, angles, tool_sd = lengths + 0.0, angles + 0.0, tool_sd + 0.0  # never -0.0
        rng = np.random.default_rng(as_int(seed, "seed", minimum=0))
        table = arm.dh
        links = tuple(
            dataclasses.replace(
                link,
                theta=link.theta + rng.normal(0.0, angles),
                d=link.d + rng.normal(0.0, lengths),
                a=link.a + rng.normal(0.0, lengths),
                alpha=link.alpha + rng.normal(0.0, angles),
            )
            for link in table.links
        )
        tool = np.array(table.transform_tool_to_dhn)
        tool[:3, 3] += rng.normal(0.0, tool_sd, 3)
        real = DHTable(links, table.convention, table.transform_dh0_to_base, tool)
        frame = np.eye(4)
        frame[:3, :3] = exp_rotation(rng.uniform(-1.0, 1.0, 3))
        direction = rng.normal(size=3)
        frame[:3, 3] = direction / np.linalg.norm(direction) * rng.uniform(1.5, 2.5)
        c = np.zeros(table.n) if compliance is None else as_float_array(compliance, "compliance")
        return cls(real, c, frame)

    @property
    def arm(self) -> Arm:
        """The real arm's rigid :class:`Arm` (Pinocchio on the perturbed URDF)."""
        arm: Arm = self.__dict__["_arm"]
        return arm

    def joint_angles(self, q: ArrayLike) -> FloatArray:
        """The angles the links take at encoder angles ``q`` [rad], ``(N, n)``: q + c tau.

        Args:
            q: Encoder angles [rad], ``(N, n)``.
        """
        angles = self.arm.check_q(q, "q").reshape(-1, self.table.n)
        deflected = angles
        for _ in range(30):  # a contraction by c dtau/dq, about 1e-2
            again = angles + self.compliance * gravity_torque(self.arm, deflected)
            if np.abs(again - deflected).max(initial=0.0) <= 1e-15:  # zero rows: done
                break
            deflected = again
        return deflected

    def measure(self, q: ArrayLike, *, noise: float = 0.013e-3, seed: int = 0) -> FloatArray:
        """Tool positions the instrument reads at encoder angles ``q``, instrument frame [m].

        Args:
            q: Encoder angles [rad], ``(N, n)``.
            noise: Standard deviation of each coordinate's measurement noise [m],
                0 to 1 (default 0.013 mm, the paper's FaroArm).
            seed: Seed of the noise.

        Returns:
            Positions [m], ``(N, 3)``.
        """
        sd = as_float(noise, "noise", minimum=0.0, maximum=1.0, unit="m") + 0.0  # never -0.0
        exact = self.arm.fk(self.joint_angles(q))[:, :3, 3]
        frame = self.transform_base_to_instrument
        seen = exact @ frame[:3, :3].T + frame[:3, 3]
        rng = np.random.default_rng(as_int(seed, "seed", minimum=0))
        out: FloatArray = seen + rng.normal(0.0, sd, seen.shape)
        return out
