"""Which parameters the data can identify: an SVD of the column-scaled Jacobian.

Columns are scaled to unit norm first, so the condition number does not
depend on units (metres against radians against rad/(N m)). Parameters are
taken in a priority order and kept while the kept set's condition number stays
under the limit; the rest are fixed at their nominal values. The order puts
the instrument frame and the tool point first, so the D-H parameters they
make redundant (the first joint's zero and offset, the whole last link) are
the ones fixed, as in the calibration literature.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._typing import FloatArray

__all__ = [
    "DEFAULT_MAX_CONDITION",
    "Selection",
    "condition_number",
    "select",
    "singular_values",
]

DEFAULT_MAX_CONDITION = 1e4
"""Largest condition number of the scaled identification Jacobian accepted.

A parameter whose column would push the kept set past it is fixed: with
0.013 mm of noise, a singular value 1e4 times below the largest already turns
micrometres of noise into millimetres of parameter error along that direction.
"""

_ZERO = 1e-12
"""Relative column norm below which a parameter has no effect on the data."""


@dataclass(frozen=True)
class Selection:
    """The identifiable subset.

    Attributes:
        kept: Column indices identified, in the Jacobian's order.
        fixed: Column indices fixed at their nominal values.
        condition: Condition number of the kept columns, scaled (>= 1).
        rank: Numerical rank of all the candidate columns, scaled.
    """

    kept: tuple[int, ...]
    fixed: tuple[int, ...]
    condition: float
    rank: int


def singular_values(matrix: FloatArray) -> FloatArray:
    """Singular values of a tall matrix, through its QR factor (the same values, a k x k SVD)."""
    if matrix.shape[0] > 2 * matrix.shape[1]:
        matrix = _r_factor(matrix)
    values: FloatArray = np.asarray(np.linalg.svd(matrix, compute_uv=False), dtype=np.float64)
    return values


def _r_factor(matrix: FloatArray) -> FloatArray:
    """R of A = QR: A's column norms and Gram matrix, every column subset's singular values."""
    r: FloatArray = np.asarray(np.linalg.qr(matrix, mode="r"), dtype=np.float64)
    return r


def condition_number(columns: FloatArray) -> float:
    """Condition number of a matrix after scaling its columns to unit norm (inf if singular)."""
    norms = np.linalg.norm(columns, axis=0)
    if columns.shape[1] == 0:
        return 1.0
    if (norms == 0.0).any():
        return math.inf
    singular = singular_values(columns / norms)
    return float(singular[0] / singular[-1]) if singular[-1] > 0.0 else math.inf


def select(matrix: FloatArray, order: list[int], max_condition: float) -> Selection:
    """The parameters of ``order`` the columns of ``matrix`` can tell apart.

    Args:
        matrix: Identification Jacobian, ``(3 N, p)``.
        order: Candidate column indices, highest priority first.
        max_condition: Largest condition number of the kept set.

    Returns:
        A :class:`Selection`.
    """
    if matrix.shape[0] > matrix.shape[1]:
        matrix = _r_factor(matrix)
    norms = np.linalg.norm(matrix, axis=0)
    scale = float(norms.max()) if norms.size else 0.0
    kept: list[int] = []
    fixed: list[int] = []
    condition = 1.0
    for j in order:
        if norms[j] <= _ZERO * scale:
            fixed.append(j)
            continue
        trial = condition_number(matrix[:, [*kept, j]])
        if trial <= max_condition:
            kept.append(j)
            condition = trial
        else:
            fixed.append(j)
    candidates = [j for j in order if norms[j] > _ZERO * scale]
    rank = 0
    if candidates:
        scaled = matrix[:, candidates] / norms[candidates]
        singular = singular_values(scaled)
        rank = int((singular > singular[0] / max_condition).sum())
    return Selection(tuple(sorted(kept)), tuple(sorted(fixed)), max(condition, 1.0), rank)
