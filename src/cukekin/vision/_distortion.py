"""Radial-tangential (Brown-Conrady) lens distortion on normalised image coordinates.

OpenCV's five-coefficient model ``(k1, k2, p1, p2, k3)``: with ``r^2 = x^2 + y^2``::

    x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)
    y_d = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y

The inverse has no closed form; :func:`undistort_normalized` runs Newton's
method with the exact 2x2 Jacobian (OpenCV's ``undistortPoints`` runs a
fixed-point iteration, which converges more slowly and less far from the centre).
"""

from __future__ import annotations

import numpy as np

from .._typing import BoolArray, FloatArray

__all__ = ["distort_normalized", "distort_xy", "distortion_jacobian", "undistort_normalized"]

NEWTON_ITERATIONS = 30
"""Most Newton steps of :func:`undistort_normalized` (it converges in 3-6 for usual lenses)."""


def distort_xy(
    x: FloatArray, y: FloatArray, coefficients: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """:func:`distort_normalized` on separate coordinate arrays (no stacking: the hot path)."""
    k1, k2, p1, p2, k3 = (float(c) for c in coefficients)
    xx, yy, xy = x * x, y * y, x * y
    r2 = xx + yy
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xd = x * radial + 2.0 * p1 * xy + p2 * (r2 + 2.0 * xx)
    yd = y * radial + p1 * (r2 + 2.0 * yy) + 2.0 * p2 * xy
    return xd, yd


def distort_normalized(xy: FloatArray, coefficients: FloatArray) -> FloatArray:
    """Distorted normalised coordinates of ideal ones.

    Args:
        xy: Ideal normalised coordinates ``(X/Z, Y/Z)``, shape ``(..., 2)``.
        coefficients: ``(k1, k2, p1, p2, k3)``, shape ``(5,)``.

    Returns:
        Distorted normalised coordinates, shape ``(..., 2)``.
    """
    out = np.empty(xy.shape)
    out[..., 0], out[..., 1] = distort_xy(xy[..., 0], xy[..., 1], coefficients)
    return out


def distortion_jacobian(xy: FloatArray, coefficients: FloatArray) -> FloatArray:
    """Jacobian of :func:`distort_normalized` with respect to ``xy``, shape ``(..., 2, 2)``.

    Args:
        xy: Ideal normalised coordinates, shape ``(..., 2)``.
        coefficients: ``(k1, k2, p1, p2, k3)``, shape ``(5,)``.
    """
    k1, k2, p1, p2, k3 = (float(c) for c in coefficients)
    x, y = xy[..., 0], xy[..., 1]
    r2 = x * x + y * y
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2)  # d radial / d r^2
    out = np.empty((*xy.shape[:-1], 2, 2))
    out[..., 0, 0] = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x
    out[..., 0, 1] = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y
    out[..., 1, 0] = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y
    out[..., 1, 1] = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x
    return out


def undistort_normalized(
    xy_distorted: FloatArray, coefficients: FloatArray
) -> tuple[FloatArray, BoolArray]:
    """Ideal normalised coordinates whose distortion is ``xy_distorted`` (Newton's method).

    Args:
        xy_distorted: Distorted normalised coordinates, shape ``(..., 2)``.
        coefficients: ``(k1, k2, p1, p2, k3)``, shape ``(5,)``.

    Returns:
        ``(xy, converged)``: the ideal coordinates ``(..., 2)``, and whether each
        row reproduces its input to a few epsilons of its size ``(...)`` (False
        where the model folds over, far outside a real lens's field).
    """
    if not np.any(coefficients):
        return xy_distorted.copy(), np.ones(xy_distorted.shape[:-1], dtype=np.bool_)
    xy = xy_distorted.copy()
    scale = 1.0 + np.abs(xy_distorted).max(axis=-1)
    tolerance = 64.0 * np.finfo(np.float64).eps * scale
    with np.errstate(all="ignore"):  # a folded row may overflow: it is reported, not returned
        for _ in range(NEWTON_ITERATIONS):
            residual = distort_normalized(xy, coefficients) - xy_distorted
            if (np.abs(residual).max(axis=-1, initial=0.0) <= tolerance).all():
                break
            jac = distortion_jacobian(xy, coefficients)
            det = jac[..., 0, 0] * jac[..., 1, 1] - jac[..., 0, 1] * jac[..., 1, 0]
            safe = np.where(np.abs(det) > 1e-12, det, 1.0)
            dx = (jac[..., 1, 1] * residual[..., 0] - jac[..., 0, 1] * residual[..., 1]) / safe
            dy = (jac[..., 0, 0] * residual[..., 1] - jac[..., 1, 0] * residual[..., 0]) / safe
            xy = xy - np.stack([dx, dy], axis=-1)
        residual = distort_normalized(xy, coefficients) - xy_distorted
        k1, k2, _, _, k3 = (float(c) for c in coefficients)
        r2 = np.sum(xy * xy, axis=-1)
        radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
        slope = radial + 2.0 * r2 * (k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2))  # d(r radial)/dr
    # on the lens's own branch: the radial map still increasing, nothing mirrored
    good = (np.abs(residual).max(axis=-1) <= tolerance) & (radial > 0.0) & (slope > 0.0)
    return xy, good & np.isfinite(xy).all(-1)
