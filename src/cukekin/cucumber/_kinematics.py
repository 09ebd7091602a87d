"""Closed-form FK and Jacobian of the cucumber arm, compiled (``cukekin._core.kin``).

The paper's arm has alpha = (90, 0, 0, -90) deg and no offsets, so its
shoulder, elbow and wrist form a planar chain in the plane of the waist angle:

    r = l2 c2 + l3 c23 + l4 c234,   z = l1 + l2 s2 + l3 s23 + l4 s234
    p = (c1 r, s1 r, z)
    R = [[c1 c234, -s1, -c1 s234], [s1 c234, c1, -s1 s234], [s234, 0, c234]]

(c23 = cos(theta2 + theta3), ..., formed from each joint's own sine and cosine
by the angle-sum formulas). The kernel is src/core/kinematics/cucumber.cpp; the
numpy implementation it replaced is the tests' oracle
(``cucumber_fk`` and ``cucumber_jacobian`` of tests/reference_kinematics.py).
"""

from __future__ import annotations

import functools

from .._core.kin import CucumberKernel
from .._typing import FloatArray
from ..model._rows import over_rows

__all__ = ["cucumber_fk", "cucumber_jacobian", "cucumber_position", "cucumber_kernel"]

Lengths = tuple[float, float, float, float]


@functools.lru_cache(maxsize=64)
def cucumber_kernel(lengths: Lengths) -> CucumberKernel:
    """The compiled kernel of an arm with lengths ``(l1, l2, l3, l4)`` [m] (cached)."""
    return CucumberKernel(*lengths)


def cucumber_fk(lengths: Lengths, q: FloatArray) -> FloatArray:
    """Base-to-tool transforms, shape ``(..., 4, 4)``, of ``q`` ``(..., 4)`` [rad].

    Raises:
        NonFiniteError: ``q`` holds NaN or an infinity (the kernel's report).
    """
    return over_rows(cucumber_kernel(lengths).fk, q, (4, 4))


def cucumber_position(lengths: Lengths, q: FloatArray, *, name: str | None = "q") -> FloatArray:
    """Tool-point positions [m], shape ``(..., 3)``, of ``q`` ``(..., 4)`` [rad].

    ``name``: as :func:`~cukekin.model._rows.over_rows`' (None: NaN rows give NaN).

    Raises:
        NonFiniteError: ``q`` holds NaN or an infinity and ``name`` is not None.
    """
    return over_rows(cucumber_kernel(lengths).position, q, (3,), name=name)


def cucumber_jacobian(lengths: Lengths, q: FloatArray) -> FloatArray:
    """Tool-point Jacobians, shape ``(..., 6, 4)``, rows [v; w] in base-frame axes.

    Raises:
        NonFiniteError: ``q`` holds NaN or an infinity (the kernel's report).
    """
    return over_rows(cucumber_kernel(lengths).jacobian, q, (6, 4))
