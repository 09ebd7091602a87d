"""Rotation vectors and matrices (SO(3) exp and log), batched, precise near 0 and pi."""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray

__all__ = ["exp_so3", "log_so3", "skew"]


def skew(w: FloatArray) -> FloatArray:
    """The cross-product matrix ``[w]x`` of vectors ``(..., 3)``, shape ``(..., 3, 3)``."""
    out = np.zeros((*w.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -w[..., 2], w[..., 1]
    out[..., 1, 0], out[..., 1, 2] = w[..., 2], -w[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -w[..., 1], w[..., 0]
    return out


def exp_so3(w: FloatArray) -> FloatArray:
    """Rotation matrices of rotation vectors ``(..., 3)`` [rad], shape ``(..., 3, 3)`` (Rodrigues).

    Small angles use the series of ``sin(t)/t`` and ``(1 - cos t)/t^2``, so
    the result keeps full precision as the angle goes to 0.
    """
    theta2 = np.sum(w * w, axis=-1)
    theta = np.sqrt(theta2)
    small = theta < 1e-4
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1.0 - theta2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - theta2 / 24.0, (1.0 - np.cos(safe)) / (safe * safe))
    k = skew(w)
    out: FloatArray = np.eye(3) + a[..., None, None] * k + b[..., None, None] * (k @ k)
    return out


def log_so3(rotation: FloatArray) -> FloatArray:
    """Rotation vectors [rad], ``(..., 3)``, of rotation matrices ``(..., 3, 3)``, angles 0 to pi.

    The angle comes from ``atan2(|sin|, cos)`` (no ``acos`` near 1); near pi the
    axis comes from the symmetric part ``(R + I) / 2 = a a^T`` instead of the
    vanishing skew part.
    """
    r = rotation
    vee = 0.5 * np.stack(
        [r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]],
        axis=-1,
    )
    s = np.linalg.norm(vee, axis=-1)
    c = 0.5 * (np.trace(r, axis1=-2, axis2=-1) - 1.0)
    theta = np.arctan2(s, c)
    factor = np.where(s > 1e-12, theta / np.where(s > 1e-12, s, 1.0), 1.0 + theta**2 / 6.0)
    out: FloatArray = factor[..., None] * vee
    near_pi = c < -0.99
    if near_pi.any():
        rn, cn = r[near_pi], c[near_pi][:, None, None]
        outer = (0.5 * (rn + np.swapaxes(rn, -1, -2)) - cn * np.eye(3)) / (1.0 - cn)  # a a^T
        column = np.argmax(np.diagonal(outer, axis1=-2, axis2=-1), axis=-1)
        axis = np.take_along_axis(outer, column[:, None, None], axis=-1)[..., 0]
        axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
        sign = np.where(np.sum(axis * vee[near_pi], axis=-1) < 0.0, -1.0, 1.0)
        out[near_pi] = (sign * theta[near_pi])[:, None] * axis
    return out
