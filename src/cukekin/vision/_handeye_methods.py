"""The AX = XB solvers: Tsai-Lenz, Park-Martin, and a Gauss-Newton refinement of both.

Each takes the relative motions of the pairs, ``A`` (the tool's) and ``B`` (the
camera's, from the target's observed poses), shape ``(M, 4, 4)``, and returns X.
The rotation comes first; the translation then solves the stacked linear
system ``(R_A - I) t_X = R_X t_B - t_A`` by least squares (both methods).
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray
from ._rotation import exp_so3, log_so3, skew

__all__ = ["park_martin", "refine", "translation_least_squares", "tsai_lenz"]

REFINE_ITERATIONS = 20


def _transform(rotation: FloatArray, translation: FloatArray) -> FloatArray:
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = rotation, translation
    return out


def translation_least_squares(a: FloatArray, b: FloatArray, rotation: FloatArray) -> FloatArray:
    """``t_X`` [m] of ``(R_A - I) t_X = R_X t_B - t_A`` over all pairs, least squares, ``(3,)``.

    Args:
        a: Tool motions, ``(M, 4, 4)``.
        b: Camera motions, ``(M, 4, 4)``.
        rotation: ``R_X``, ``(3, 3)``.
    """
    lhs = (a[:, :3, :3] - np.eye(3)).reshape(-1, 3)
    rhs = (b[:, :3, 3] @ rotation.T - a[:, :3, 3]).reshape(-1)
    solution = np.asarray(np.linalg.lstsq(lhs, rhs, rcond=None)[0], dtype=np.float64)
    return solution


def _tsai_lenz_rotation(ra: FloatArray, rb: FloatArray) -> FloatArray:
    """Tsai and Lenz's ``R_X`` from the pairs' rotations ``(M, 3, 3)`` (singular at 180 deg)."""

    def modified(rotation: FloatArray) -> FloatArray:
        w = log_so3(rotation)
        angle = np.linalg.norm(w, axis=-1, keepdims=True)
        scale = np.where(angle > 0.0, 2.0 * np.sin(angle / 2.0) / np.where(angle > 0, angle, 1), 1)
        out: FloatArray = scale * w
        return out

    pa, pb = modified(ra), modified(rb)
    lhs = skew(pa + pb).reshape(-1, 3)
    rhs = (pb - pa).reshape(-1)
    prime = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
    p: FloatArray = 2.0 * prime / np.sqrt(1.0 + prime @ prime)
    n2 = float(p @ p)
    rotation = (1.0 - n2 / 2.0) * np.eye(3) + 0.5 * (
        np.outer(p, p) + np.sqrt(max(4.0 - n2, 0.0)) * skew(p)
    )
    u, _, vt = np.linalg.svd(rotation)  # remove the rounding of the closed form
    out: FloatArray = u @ vt
    return out


def tsai_lenz(a: FloatArray, b: FloatArray) -> FloatArray:
    """Tsai and Lenz (1989): the rotation from modified Rodrigues vectors ``2 sin(t/2) axis``.

    ``[P_A + P_B]x P' = P_B - P_A`` by least squares, then
    ``P = 2 P' / sqrt(1 + |P'|^2)`` and ``R_X`` from ``P`` (their Eq. 10-12).
    ``P' = tan(t/2) axis`` is infinite for a camera turned 180 deg on the
    tool (mounted upside down, say), where the closed form (OpenCV's too)
    returns a wrong rotation; so it is solved for ``X R0^T`` too (``B``
    turned into ``R0 B R0^T``), ``R0`` a quarter turn about each axis in
    turn, and the rotation that best fits every pair is kept (one of the
    four is at least 48 deg from the singularity).

    Args:
        a: Tool motions, ``(M, 4, 4)``.
        b: Camera motions, ``(M, 4, 4)``.

    Returns:
        X, ``(4, 4)``.
    """
    ra, rb = a[:, :3, :3], b[:, :3, :3]
    candidates = [_tsai_lenz_rotation(ra, rb)]
    for r0 in exp_so3(0.5 * np.pi * np.eye(3)):
        candidates.append(_tsai_lenz_rotation(ra, r0 @ rb @ r0.T) @ r0)
    fits = [np.sum(log_so3(ra @ r @ np.swapaxes(r @ rb, -1, -2)) ** 2) for r in candidates]
    rotation = candidates[int(np.argmin(fits))]
    return _transform(rotation, translation_least_squares(a, b, rotation))


def park_martin(a: FloatArray, b: FloatArray) -> FloatArray:
    """Park and Martin (1994): ``R_X`` maps the camera's rotation vectors onto the tool's.

    ``log R_A = R_X log R_B`` for every pair; their ``(M^T M)^(-1/2) M^T`` with
    ``M = sum beta alpha^T`` is the orthogonal Procrustes solution, computed
    here by an SVD (Kabsch), which stays a proper rotation and needs no
    inverse square root.

    Args:
        a: Tool motions, ``(M, 4, 4)``.
        b: Camera motions, ``(M, 4, 4)``.

    Returns:
        X, ``(4, 4)``.
    """
    alpha, beta = log_so3(a[:, :3, :3]), log_so3(b[:, :3, :3])
    u, _, vt = np.linalg.svd(alpha.T @ beta)
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    rotation = u @ np.diag([1.0, 1.0, d]) @ vt
    return _transform(rotation, translation_least_squares(a, b, rotation))


def residuals(a: FloatArray, b: FloatArray, x: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The residuals of ``A X = X B`` per pair: rotation [rad] and translation [m], ``(M, 3)`` each.

    Args:
        a: Tool motions, ``(M, 4, 4)``.
        b: Camera motions, ``(M, 4, 4)``.
        x: The hand-eye transform, ``(4, 4)``.
    """
    left, right = a @ x, x @ b
    rotation = log_so3(left[:, :3, :3] @ np.swapaxes(right[:, :3, :3], -1, -2))
    translation: FloatArray = left[:, :3, 3] - right[:, :3, 3]
    return rotation, translation


def _se3_exp(step: FloatArray) -> FloatArray:
    out = np.eye(4)
    out[:3, :3] = exp_so3(step[:3])
    out[:3, 3] = step[3:]
    return out


def _pose_residuals(
    g: FloatArray, c: FloatArray, x: FloatArray, y: FloatArray, length: float
) -> FloatArray:
    """``Y^-1 G_i X C_i`` off the identity, ``(N, 6)``: rotation * ``length``, translation [m]."""
    inverse_y = np.linalg.inv(y)
    e = inverse_y @ g @ x @ c
    return np.concatenate([length * log_so3(e[:, :3, :3]), e[:, :3, 3]], axis=-1)


def refine(g: FloatArray, c: FloatArray, x: FloatArray, length: float) -> FloatArray:
    """Gauss-Newton on every pose's closure ``G_i X C_i = Y`` (X and the target's pose Y together).

    One residual per pose (the pairs' residuals share their poses' noise and
    count each pose N - 1 times): the rotation weighted by ``length`` [m] (the
    target's typical distance from the camera, so an angle counts like the
    shift it makes there), then the translation. X and Y are perturbed on the left.

    Args:
        g: Tool poses (eye-to-hand: their inverses), ``(N, 4, 4)``.
        c: The target's observed poses, ``(N, 4, 4)``.
        x: Start, ``(4, 4)``.
        length: Weight of the rotation residual [m] > 0.

    Returns:
        The refined X, ``(4, 4)``; ``x`` itself if no step lowers the cost.
    """
    closure = g @ x @ c
    u, _, vt = np.linalg.svd(closure[:, :3, :3].sum(axis=0))
    y = np.eye(4)
    y[:3, :3] = u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt)) or 1.0]) @ vt
    y[:3, 3] = closure[:, :3, 3].mean(axis=0)
    best = (x, y)
    res = _pose_residuals(g, c, x, y, length)
    best_cost = float(np.sum(res**2))
    h = 1e-7
    for _ in range(REFINE_ITERATIONS):
        x, y = best
        jac = np.empty((res.size, 12))
        for k in range(12):
            d = np.zeros(12)
            d[k] = h
            plus = _pose_residuals(g, c, _se3_exp(d[:6]) @ x, _se3_exp(d[6:]) @ y, length)
            minus = _pose_residuals(g, c, _se3_exp(-d[:6]) @ x, _se3_exp(-d[6:]) @ y, length)
            jac[:, k] = ((plus - minus) / (2 * h)).reshape(-1)
        step = np.asarray(np.linalg.lstsq(jac, -res.reshape(-1), rcond=None)[0], dtype=np.float64)
        candidate = (_se3_exp(step[:6]) @ x, _se3_exp(step[6:]) @ y)
        res_new = _pose_residuals(g, c, *candidate, length)
        cost = float(np.sum(res_new**2))
        if not cost < best_cost:
            break
        done = best_cost - cost <= 1e-12 * best_cost
        best, best_cost, res = candidate, cost, res_new
        if done:
            break
    return best[0]
