"""Where to measure: configurations that make the parameters observable.

The observability index is Borm and Menq's O1, the geometric mean of the
singular values of the identification Jacobian over the identifiable
parameters, divided by sqrt(N), with the parameters scaled once (by their
columns' RMS over a reference pool of random configurations), so that indices
of different pose sets compare. Maximising it is D-optimal design: a greedy
pass adds the candidate that most raises det(J^T J) (the matrix determinant
lemma scores every candidate at once), then Fedorov exchanges swap a chosen
pose for a better candidate until none helps.
"""

from __future__ import annotations

import math

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import ArrayLike, FloatArray
from .._validate import as_int
from ..model._arm import Arm
from ._fit import as_flag, nominal_parameters, require_dh_arm
from ._model import deflected_torque, jacobian
from ._select import DEFAULT_MAX_CONDITION, select, singular_values

__all__ = ["calibration_poses", "observability_index"]

_POOL = 500  # configurations of the reference pool (scales and identifiable set)


def _order(n: int, compliance: bool, frame_known: bool) -> list[int]:
    order = [] if frame_known else list(range(6))
    order += list(range(6 + 4 * n, 6 + 4 * n + 3)) + list(range(6, 6 + 4 * n))
    if compliance:
        order += list(range(6 + 4 * n + 3, 6 + 5 * n + 3))
    return order


def _random(arm: Arm, count: int, rng: np.random.Generator) -> FloatArray:
    lower = np.maximum(arm.lower, -math.pi)
    upper = np.minimum(arm.upper, math.pi)
    q: FloatArray = rng.uniform(lower, upper, (count, arm.n))
    return q


def _blocks(arm: Arm, q: FloatArray, compliance: bool) -> FloatArray:
    """Per-configuration Jacobians of the nominal model, ``(N, 3, p)``."""
    params = nominal_parameters(arm)
    torque = deflected_torque(arm, params, q) if compliance else np.zeros_like(q)
    return jacobian(params, arm.dh.transform_dh0_to_base, q, torque)


def _reference(arm: Arm, compliance: bool, frame_known: bool) -> tuple[list[int], FloatArray]:
    """Identifiable columns and their scales, from a fixed pool of random configurations."""
    pool = _random(arm, _POOL, np.random.default_rng(12345))
    blocks = _blocks(arm, pool, compliance)
    matrix = blocks.reshape(3 * _POOL, -1)
    kept = list(select(matrix, _order(arm.n, compliance, frame_known), DEFAULT_MAX_CONDITION).kept)
    scale = np.linalg.norm(matrix[:, kept], axis=0) / math.sqrt(_POOL)
    return kept, scale


def _index(blocks: FloatArray) -> float:
    matrix = blocks.reshape(-1, blocks.shape[-1])
    if matrix.shape[0] < matrix.shape[1]:
        return 0.0  # fewer equations than parameters
    singular = singular_values(matrix)
    if singular[-1] <= 1e-12 * singular[0]:
        return 0.0
    return float(np.exp(np.mean(np.log(singular))) / math.sqrt(blocks.shape[0]))


def observability_index(
    arm: Arm, q: ArrayLike, *, compliance: bool = True, frame_known: bool = False
) -> float:
    """Borm and Menq's O1 of a set of measurement configurations (larger is better).

    Args:
        arm: The nominal arm (a D-H arm).
        q: Configurations [rad], ``(N, n)``.
        compliance: Whether the calibration will identify joint compliances.
        frame_known: Whether the instrument's frame will be given.

    Returns:
        The geometric mean of the singular values of the scaled identification
        Jacobian over the identifiable parameters, over sqrt(N); 0 when the set
        cannot identify them all.

    Raises:
        InvalidArgumentError: ``arm`` is not a D-H arm.
        ShapeError: ``q`` is not ``(N, n)``.
    """
    arm = require_dh_arm(arm)
    compliance = as_flag(compliance, "compliance")
    frame_known = as_flag(frame_known, "frame_known")
    angles = arm.check_q(q, "q").reshape(-1, arm.n)
    kept, scale = _reference(arm, compliance, frame_known)
    return _index(_blocks(arm, angles, compliance)[:, :, kept] / scale)


def _gains(blocks: FloatArray, information: FloatArray) -> FloatArray:
    """Log det(I + B_c A^-1 B_c^T) of every candidate: what adding it does to log det A."""
    inverse = np.linalg.inv(information)
    m = (blocks @ inverse) @ blocks.transpose(0, 2, 1) + np.eye(3)  # positive definite
    det = (
        m[:, 0, 0] * (m[:, 1, 1] * m[:, 2, 2] - m[:, 1, 2] * m[:, 2, 1])
        - m[:, 0, 1] * (m[:, 1, 0] * m[:, 2, 2] - m[:, 1, 2] * m[:, 2, 0])
        + m[:, 0, 2] * (m[:, 1, 0] * m[:, 2, 1] - m[:, 1, 1] * m[:, 2, 0])
    )
    gains: FloatArray = np.log(np.maximum(det, 1.0))  # det >= 1: adding data never loses
    return gains


def calibration_poses(
    arm: Arm,
    n: int,
    *,
    seed: int = 0,
    compliance: bool = True,
    frame_known: bool = False,
    candidates: int = 1000,
) -> FloatArray:
    """``n`` configurations inside the limits that make the calibration well observed.

    D-optimal design over random candidates inside the joint limits: greedy,
    then Fedorov exchanges; the result maximises det(J^T J) of the scaled
    identification Jacobian, and so raises :func:`observability_index`.

    Args:
        arm: The nominal arm (a D-H arm).
        n: Number of configurations (1 to ``candidates``).
        seed: Seed of the candidates.
        compliance: Whether the calibration will identify joint compliances.
        frame_known: Whether the instrument's frame will be given.
        candidates: Random candidates to choose from (10 to 100000).

    Returns:
        Joint angles [rad], ``(n, arm.n)``, inside the limits.

    Raises:
        InvalidArgumentError: ``arm`` is not a D-H arm; ``n``, ``seed`` or
            ``candidates`` out of range.
    """
    arm = require_dh_arm(arm)
    compliance = as_flag(compliance, "compliance")
    frame_known = as_flag(frame_known, "frame_known")
    pool_size = as_int(candidates, "candidates", minimum=10, maximum=100_000)
    count = as_int(n, "n", minimum=1, maximum=pool_size)
    rng = np.random.default_rng(as_int(seed, "seed", minimum=0))
    pool = _random(arm, pool_size, rng)
    kept, scale = _reference(arm, compliance, frame_known)
    blocks = _blocks(arm, pool, compliance)[:, :, kept] / scale
    size = len(kept)
    information = 1e-6 * np.eye(size)  # a prior that makes the first picks well posed
    chosen: list[int] = []
    for _ in range(count):
        gains = _gains(blocks, information)
        gains[chosen] = -np.inf
        best = int(np.argmax(gains))
        chosen.append(best)
        information = information + blocks[best].T @ blocks[best]
    for _ in range(10):
        improved = False
        for place in range(count):
            removed = information - blocks[chosen[place]].T @ blocks[chosen[place]]
            gains = _gains(blocks, removed)
            gains[chosen] = -np.inf
            best = int(np.argmax(gains))
            current = float(np.linalg.slogdet(information)[1])
            if float(np.linalg.slogdet(removed)[1]) + gains[best] > current + 1e-9:
                chosen[place] = best
                information = removed + blocks[best].T @ blocks[best]
                improved = True
        if not improved:
            break
    q: FloatArray = pool[chosen]
    if not arm.within_limits(q).all():  # pragma: no cover - drawn inside the limits
        raise InvalidArgumentError("arm", "finite joint limits", "poses outside them")
    return q
