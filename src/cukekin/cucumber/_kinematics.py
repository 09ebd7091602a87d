"""Closed-form batch FK and Jacobian of the cucumber arm.

The paper's arm has alpha = (90, 0, 0, -90) deg and no offsets, so its
shoulder, elbow and wrist form a planar chain in the plane of the waist angle:

    r = l2 c2 + l3 c23 + l4 c234,   z = l1 + l2 s2 + l3 s23 + l4 s234
    p = (c1 r, s1 r, z)
    R = [[c1 c234, -s1, -c1 s234], [s1 c234, c1, -s1 s234], [s234, 0, c234]]

(c23 = cos(theta2 + theta3), ...). The Jacobian's columns are z0 x p for the
waist and z1 x (p - o_k) = (-c1 h_k, -s1 h_k, rho_k) for the others, with
z1 = (s1, -c1, 0) and (rho_k, h_k) the tool's radial and vertical offset from
joint k. Four half-angle tangents and a few dozen multiply-adds per
configuration instead of the general D-H product's link-by-link updates; the
tests hold both to Pinocchio.
"""

from __future__ import annotations

import numpy as np

from .._parallel import for_each_chunk
from .._typing import FloatArray
from ..model._kinematics import cos_sin

__all__ = ["cucumber_fk", "cucumber_jacobian"]


def _angles(q_t: FloatArray) -> tuple[FloatArray, ...]:
    """c1, s1, c2, s2, c23, s23, c234, s234 of a joint-major chunk (4, m)."""
    t23 = np.add(q_t[1], q_t[2])
    t234 = np.add(t23, q_t[3])
    c1, s1 = cos_sin(q_t[0])
    c2, s2 = cos_sin(q_t[1])
    c23, s23 = cos_sin(t23)
    c234, s234 = cos_sin(t234)
    return c1, s1, c2, s2, c23, s23, c234, s234


def cucumber_fk(lengths: tuple[float, float, float, float], q: FloatArray) -> FloatArray:
    """Base-to-tool transforms, shape ``(..., 4, 4)``, of ``q`` ``(..., 4)`` [rad]."""
    l1, l2, l3, l4 = lengths
    batch = q.shape[:-1]
    flat = q.reshape(-1, 4)
    out = np.empty((flat.shape[0], 4, 4))
    out[:, 3, :3] = 0.0
    out[:, 3, 3] = 1.0
    out[:, 2, 1] = 0.0

    def kernel(lo: int, hi: int) -> None:
        c1, s1, c2, s2, c23, s23, c234, s234 = _angles(np.ascontiguousarray(flat[lo:hi].T))
        block = out[lo:hi]
        r = c2 * l2
        r += c23 * l3
        r += c234 * l4
        z = s2 * l2
        z += s23 * l3
        z += s234 * l4
        z += l1
        np.multiply(c1, r, out=block[:, 0, 3])
        np.multiply(s1, r, out=block[:, 1, 3])
        block[:, 2, 3] = z
        np.multiply(c1, c234, out=block[:, 0, 0])
        np.multiply(s1, c234, out=block[:, 1, 0])
        block[:, 2, 0] = s234
        np.negative(s1, out=block[:, 0, 1])
        block[:, 1, 1] = c1
        np.multiply(c1, s234, out=block[:, 0, 2])
        np.negative(block[:, 0, 2], out=block[:, 0, 2])
        np.multiply(s1, s234, out=block[:, 1, 2])
        np.negative(block[:, 1, 2], out=block[:, 1, 2])
        block[:, 2, 2] = c234

    for_each_chunk(flat.shape[0], kernel)
    return out.reshape(*batch, 4, 4)


def cucumber_jacobian(lengths: tuple[float, float, float, float], q: FloatArray) -> FloatArray:
    """Tool-point Jacobians, shape ``(..., 6, 4)``, rows [v; w] in base-frame axes."""
    _, l2, l3, l4 = lengths  # the base height does not move the tool
    batch = q.shape[:-1]
    flat = q.reshape(-1, 4)
    out = np.empty((flat.shape[0], 6, 4))
    out[:, 2, 0] = 0.0  # the waist moves the tool horizontally
    out[:, 3:5, 0] = 0.0
    out[:, 5, 0] = 1.0  # about z0
    out[:, 5, 1:] = 0.0

    def kernel(lo: int, hi: int) -> None:
        c1, s1, c2, s2, c23, s23, c234, s234 = _angles(np.ascontiguousarray(flat[lo:hi].T))
        block = out[lo:hi]
        rho4 = c234 * l4  # tool from the wrist
        h4 = s234 * l4
        rho3 = c23 * l3
        rho3 += rho4  # from the elbow
        h3 = s23 * l3
        h3 += h4
        rho2 = c2 * l2
        rho2 += rho3  # from the shoulder: r
        h2 = s2 * l2
        h2 += h3
        np.multiply(s1, rho2, out=block[:, 0, 0])  # z0 x p = (-y, x, 0)
        np.negative(block[:, 0, 0], out=block[:, 0, 0])
        np.multiply(c1, rho2, out=block[:, 1, 0])
        for k, (rho, h) in enumerate(((rho2, h2), (rho3, h3), (rho4, h4)), start=1):
            np.multiply(c1, h, out=block[:, 0, k])
            np.negative(block[:, 0, k], out=block[:, 0, k])
            np.multiply(s1, h, out=block[:, 1, k])
            np.negative(block[:, 1, k], out=block[:, 1, k])
            block[:, 2, k] = rho
            block[:, 3, k] = s1
            np.negative(c1, out=block[:, 4, k])

    for_each_chunk(flat.shape[0], kernel)
    return out.reshape(*batch, 6, 4)
