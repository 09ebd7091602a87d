"""The closed-form IK in plain numpy: the independent oracle of the compiled kernel.

The library's solver is the C++ kernel (src/core/ik/closed_form.hpp). This is the
same formulation written again with numpy's own ``arctan2`` and ``sqrt``, every
branch of every row computed (no blocks, no skipped branches, no SIMD polynomial),
then the choice among them. The tests hold the kernel to it within a few ulp.
"""

from __future__ import annotations

import math

import numpy as np

import cukekin as ck
from cukekin.ik._closed_form import LIMIT_TOLERANCE, LIMIT_TOLERANCE_MAX, REACH_TOLERANCE

OK, SINGULAR, OUT, LIMIT, NONFINITE = (int(s) for s in ck.IKStatus)


def all_branches(
    arm: ck.CucumberArm,
    target: np.ndarray,
    pitch: np.ndarray,
    axis_t1: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Every branch: q (n, 4, 4) [rad] (branch, joint), status (n, 4).

    Args:
        arm: The geometry and limits.
        target: Tool positions [m], shape (n, 3).
        pitch: theta2 + theta3 + theta4 [rad], shape (n,).
        axis_t1: The waist angle wanted on the base axis, shape (n,), or None (0).
    """
    l1, l2, l3, l4 = arm.lengths
    lower, upper = np.asarray(arm.dh.lower), np.asarray(arm.dh.upper)
    n = target.shape[0]
    k0, full2, fold2, ab = l2 * l2 + l3 * l3, (l2 + l3) ** 2, (l2 - l3) ** 2, l2 * l2 - l3 * l3
    clamp = -REACH_TOLERANCE * full2 * (4.0 * l2 * l3)
    q = np.empty((n, 4, 4))
    status = np.empty((n, 4), dtype=np.int8)
    with np.errstate(all="ignore"):
        x, y, z = target[:, 0], target[:, 1], target[:, 2]
        finite = np.isfinite(target).all(axis=1)
        r2 = x * x + y * y
        r = np.sqrt(r2)
        axis = r2 == 0.0
        wanted = np.zeros(n) if axis_t1 is None else axis_t1
        free = np.clip(wanted, lower[0], upper[0])
        opposite = np.array([math.remainder(v + math.pi, 2 * math.pi) for v in free])
        waist_angle = {
            1: np.where(axis, free, np.arctan2(y, x)),
            -1: np.where(axis, opposite, np.arctan2(-y, -x)),
        }
        cos_pitch = np.where(pitch == 0.0, l4, l4 * np.cos(pitch))
        w = z - np.where(pitch == 0.0, l1, l1 + l4 * np.sin(pitch))
        for k, (waist, elbow) in enumerate(ck.IK_BRANCHES):
            u = waist * r - cos_pitch
            rho2 = u * u + w * w
            s3sq = (full2 - rho2) * (rho2 - fold2)
            reach = s3sq >= clamp
            s3 = np.sqrt(np.where(s3sq > 0.0, s3sq, 0.0))
            a = rho2 + ab
            b = elbow * s3
            t2 = np.arctan2(w * a - u * b, u * a + w * b)
            t3 = elbow * np.arctan2(s3, rho2 - k0)
            t4 = pitch - (t2 + t3)
            angles = np.stack([waist_angle[waist], t2, t3, t4], axis=1)
            tol = LIMIT_TOLERANCE * (1.0 + rho2 / s3)
            tol = np.where(tol < LIMIT_TOLERANCE_MAX, tol, LIMIT_TOLERANCE_MAX)[:, None]
            inside = ((angles >= lower - tol) & (angles <= upper + tol)).all(axis=1)
            valid = finite & reach & inside
            status[:, k] = np.where(
                ~finite,
                NONFINITE,
                np.where(~reach, OUT, np.where(~inside, LIMIT, np.where(axis, SINGULAR, OK))),
            )
            q[:, k] = np.where(valid[:, None], np.clip(angles, lower, upper), np.nan)
    return q, status


def solve(
    arm: ck.CucumberArm,
    target: np.ndarray,
    pitch: np.ndarray,
    q_near: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The chosen branch per row: q (n, 4), status (n,).

    The first valid branch in the order of ``IK_BRANCHES``, or with ``q_near``
    (n, 4) the valid one nearest it; a row with none reports ``NON_FINITE``,
    else ``JOINT_LIMIT`` if some branch reaches it, else ``OUT_OF_REACH``.
    """
    q4, s4 = all_branches(arm, target, pitch, None if q_near is None else q_near[:, 0])
    n = target.shape[0]
    valid = s4 <= SINGULAR
    if q_near is None:
        pick = np.argmax(valid, axis=1)
    else:
        scale = 1.0 / np.maximum(1.0, np.abs(q_near).max(axis=1))
        with np.errstate(invalid="ignore"):
            d = (q4 - q_near[:, None, :]) * scale[:, None, None]
            cost = ((d[..., 0] ** 2 + d[..., 1] ** 2) + d[..., 2] ** 2) + d[..., 3] ** 2
        pick = np.argmin(np.where(valid, cost, np.inf), axis=1)
    rows = np.arange(n)
    q = q4[rows, pick]
    status = s4[rows, pick]
    none = ~valid.any(axis=1)
    status[none] = np.where(
        (s4[none] == NONFINITE).any(axis=1),
        NONFINITE,
        np.where((s4[none] == LIMIT).any(axis=1), LIMIT, OUT),
    )
    q[none] = np.nan
    return q, status
