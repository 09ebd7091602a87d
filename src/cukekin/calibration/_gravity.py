"""The torque gravity puts on each joint, from the arm's URDF masses (Pinocchio)."""

from __future__ import annotations

from typing import Any

from .._typing import FloatArray
from ..model._arm import Arm
from ._fit import require_dh_arm
from ._model import gravity_torque as _gravity_torque

__all__ = ["gravity_torque"]


def gravity_torque(arm: Arm, q: Any) -> FloatArray:
    """Torque gravity applies to each joint [N m] (minus Pinocchio's ``computeGeneralizedGravity``).

    The masses and inertias are the URDF's: for a D-H arm, PVC cylinders of
    radius 20 mm along each link (1400 kg/m^3; :func:`cukekin.to_urdf`), about
    0.5, 0.8 and 0.3 kg for the cucumber arm's links 2-4. Gravity is -9.81 m/s^2
    along the base's z axis (the waist axis vertical). A compliant joint turns
    by its compliance times this torque.

    Args:
        arm: A D-H arm.
        q: Joint angles [rad], ``(n,)`` or ``(..., n)``.

    Returns:
        Torques [N m], the shape of ``q``.

    Raises:
        InvalidArgumentError: ``arm`` is not a D-H arm.
        ShapeError: ``q`` is not ``(..., n)``.
        NonFiniteError: ``q`` holds NaN or an infinity.
    """
    arm = require_dh_arm(arm)
    angles = arm.check_q(q, "q")
    out: FloatArray = _gravity_torque(arm, angles.reshape(-1, arm.n)).reshape(angles.shape)
    return out
