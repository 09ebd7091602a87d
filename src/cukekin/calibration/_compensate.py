"""Compensation: commanded angles that put the real tool on targets (Newton from the closed form).

The paper's closed form on the nominal arm gives the start; Newton steps on
the calibrated, compliant model then solve, per target,

    p(q) = target   (3 rows, instrument frame)
    sum_{i=2..4} (q_i + dtheta_i + c_i tau_i(q)) = pitch   (the wrist constraint)

where ``q`` are the commanded (encoder) angles, ``dtheta`` the identified
zero errors and ``c_i tau_i`` the gravity deflection: the wrist constraint
holds for the angles the links really take, not only for the commands. The
Jacobian is the model's geometric one (the slow change of the gravity torque
with ``q`` is left out: the steps still contract, by about ``c dtau/dq``, a
few parts in a thousand).
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray, Int8Array
from ..cucumber._arm import CucumberArm
from ..model._ik_solution import IKStatus
from ._model import Parameters, deflected_torque, jacobian, positions

__all__ = ["TOLERANCE", "refine", "solve"]

TOLERANCE = 1e-9
"""[m] Position residual of the model at which Newton stops (a nanometre: far
below what a calibration predicts, so the model's error is what remains)."""

_ITERATIONS = 30


def solve(
    nominal: CucumberArm, params: Parameters, targets: FloatArray, pitch: float
) -> tuple[FloatArray, Int8Array]:
    """Commanded angles ``(M, 4)`` (NaN where not solved) and a status per target.

    Args:
        nominal: The nominal arm (its closed form seeds Newton; its URDF masses
            give the torques).
        params: The calibrated model.
        targets: Tool targets in the instrument frame [m], ``(M, 3)``.
        pitch: theta2 + theta3 + theta4 [rad] of the deflected links.
    """
    count = targets.shape[0]
    q = np.full((count, 4), np.nan)
    status = np.full(count, int(IKStatus.NON_FINITE), dtype=np.int8)
    finite = np.isfinite(targets).all(axis=1)
    if not finite.any():
        return q, status
    rotation, shift = params.frame[:3, :3], params.frame[:3, 3]
    with np.errstate(over="ignore", invalid="ignore"):  # huge targets: out of reach below
        in_base = (targets[finite] - shift) @ rotation
    seed = nominal.ik(in_base, pitch=pitch)
    rows = np.flatnonzero(finite)
    status[rows] = seed.status
    solved = rows[np.asarray(seed.ok)]
    if solved.size == 0:
        return q, status
    guess = np.array(seed.q)[np.asarray(seed.ok)]
    refined, failed = refine(nominal, params, targets[solved], guess, np.full(solved.size, pitch))
    status[solved[failed >= 0]] = failed[failed >= 0]
    q[solved] = refined
    return q, status


def refine(
    nominal: CucumberArm, params: Parameters, goal: FloatArray, guess: FloatArray, pitch: FloatArray
) -> tuple[FloatArray, Int8Array]:
    """Newton from the seeds ``guess`` ``(M, 4)`` to the targets ``goal`` ``(M, 3)``.

    Args:
        nominal: The nominal arm (limits, masses).
        params: The model, in the frame of ``goal``.
        goal: Tool targets [m], ``(M, 3)``, finite.
        guess: Seeds [rad], ``(M, 4)``, finite.
        pitch: theta2 + theta3 + theta4 [rad] of the (deflected) links, ``(M,)``.

    Returns:
        The commanded angles ``(M, 4)``, NaN where not solved, and per row -1
        (solved) or the status code of the failure (``OUT_OF_REACH``: Newton did
        not converge; ``JOINT_LIMIT``: it did, outside the limits).
    """
    count = goal.shape[0]
    base = nominal.dh.transform_dh0_to_base
    nominal_theta = np.array([link.theta for link in nominal.dh.links])
    shift_theta = params.theta - nominal_theta
    converged = np.zeros(count, dtype=bool)
    rigid = not params.compliance.any()
    guess = np.array(guess, dtype=np.float64)
    for _ in range(_ITERATIONS if count else 0):
        torque = (  # a rigid model (the calibrated arm's IK) needs no gravity
            np.zeros_like(guess) if rigid else deflected_torque(nominal, params, guess)
        )
        error = goal - positions(params, base, guess, torque)
        wrist = pitch - (guess + shift_theta + params.compliance * torque)[:, 1:].sum(axis=1)
        converged = np.linalg.norm(error, axis=1) <= TOLERANCE
        if converged.all():
            break
        jac = jacobian(params, base, guess, torque)[:, :, 6 : 6 + 16 : 4]  # the theta columns
        system = np.concatenate([jac, np.broadcast_to([[[0.0, 1.0, 1.0, 1.0]]], (count, 1, 4))], 1)
        rhs = np.concatenate([error, wrist[:, None]], axis=1)
        guess = guess + _steps(system, rhs)
    inside = nominal.within_limits(guess) if count else np.zeros(0, dtype=bool)
    good = converged & inside & np.isfinite(guess).all(axis=1)
    failed = np.full(count, -1, dtype=np.int8)
    failed[~converged] = int(IKStatus.OUT_OF_REACH)
    failed[converged & ~inside] = int(IKStatus.JOINT_LIMIT)
    q = np.full((count, 4), np.nan)
    q[good] = guess[good]
    return q, failed


def _steps(system: FloatArray, rhs: FloatArray) -> FloatArray:
    """Newton steps ``(M, 4)``: ``solve``, or the pseudo-inverse when a row's system is singular.

    (On the waist axis the waist's column vanishes: ``numpy.linalg.solve`` of the
    stack would raise for every row.)
    """
    try:
        raw = np.linalg.solve(system, rhs[..., None])
    except np.linalg.LinAlgError:
        raw = np.linalg.pinv(system) @ rhs[..., None]
    steps: FloatArray = np.asarray(raw[..., 0], dtype=np.float64)
    return steps
