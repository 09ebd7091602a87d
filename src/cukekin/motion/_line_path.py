"""The joints of a straight tool line: IK of its samples and the path's derivatives.

For samples ``points`` at path parameters ``s`` of the segment ``p0 + delta s``,
each function returns ``(q, q_s, q_ss, first_bad, why)``: the joints, their
first and second derivatives with respect to ``s`` (which depend on the
geometry only, not on the time law), and the first sample that could not be
solved (or None) with the reason.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray
from ..ik import solve_ik
from ..ik._closed_form import ClosedFormIK
from ..model import Arm

__all__ = ["PathSamples", "branch_jump", "path", "turned"]

PathSamples = tuple[FloatArray, FloatArray, FloatArray, int | None, str]
"""``(q, q_s, q_ss, first_bad, why)`` of a line's samples."""


def turned(turn: tuple[FloatArray, FloatArray], s: FloatArray) -> FloatArray:
    """The rotations ``R0 exp(s [w])`` (Rodrigues), shape ``(N, 3, 3)``, for ``turn = (R0, w)``."""
    r0, w = turn
    angle = float(np.linalg.norm(w))
    if angle == 0.0:
        return np.broadcast_to(r0, (s.shape[0], 3, 3)).copy()
    k = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]]) / angle
    theta = (s * angle)[:, None, None]
    steps = np.eye(3) + np.sin(theta) * k + (1.0 - np.cos(theta)) * (k @ k)
    rotations: FloatArray = r0 @ steps
    return rotations


def _cucumber_path(
    solver: ClosedFormIK, points: FloatArray, delta: FloatArray, q_start: FloatArray, pitch: float
) -> tuple[FloatArray, FloatArray, FloatArray, int | None, str]:
    """Batch IK of the samples and the path derivatives in closed form.

    With the pitch fixed, the waist follows ``atan2(y, x)`` and the shoulder
    and elbow solve the planar two-link problem of the wrist point
    ``(r - l4 cos pitch, z - l1 - l4 sin pitch)``; the wrist is
    ``pitch - theta2 - theta3``. Differentiating these along the line gives
    ``q_s`` and ``q_ss`` without a Jacobian solve.

    Returns:
        ``(q, q_s, q_ss, first_bad, why)``: ``first_bad`` the first sample the
        IK did not solve or that is singular, else None.
    """
    # The default branch order is the fast path; it is q_start's branch when its first
    # sample is q_start. Otherwise the nearest branch to q_start is asked for.
    solution = solver.solve(points, pitch)
    if not (solution.ok[0] and np.abs(solution.q[0] - q_start).max() <= 1e-9):
        solution = solver.solve(points, pitch, q_start)
    bad = ~np.asarray(solution.ok)
    q = np.array(solution.q)
    _, l2, l3, _ = solver.lengths
    x, y = points[:, 0], points[:, 1]
    dx, dy, dz = (float(v) for v in delta)
    t1, t2, t3 = q[:, 0], q[:, 1], q[:, 2]
    c1, s1 = np.cos(t1), np.sin(t1)
    r = x * c1 + y * s1  # signed: the back branch has r < 0
    s3 = np.sin(t3)
    singular = ~bad & ((np.abs(r) < 1e-9) | (np.abs(s3) < 1e-9))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        rho2 = x * x + y * y
        n = x * dy - y * dx
        t1_s = n / rho2
        t1_ss = -2.0 * n * (x * dx + y * dy) / (rho2 * rho2)
        r_s = (x * dx + y * dy) / r
        r_ss = (dx * dx + dy * dy - r_s * r_s) / r
        c2, s2 = np.cos(t2), np.sin(t2)
        c23, s23 = np.cos(t2 + t3), np.sin(t2 + t3)
        det = l2 * l3 * s3
        # [u_s, w_s] = P [t2_s, t3_s], P = [[-l2 s2 - l3 s23, -l3 s23], [l2 c2 + l3 c23, l3 c23]]
        p11, p12 = -l2 * s2 - l3 * s23, -l3 * s23
        p21, p22 = l2 * c2 + l3 * c23, l3 * c23
        t2_s = (p22 * r_s - p12 * dz) / det
        t3_s = (-p21 * r_s + p11 * dz) / det
        t23_s = t2_s + t3_s
        # Second derivative: P [t2_ss, t3_ss] = [u_ss, w_ss] - (the centripetal terms).
        cu = -l2 * c2 * t2_s * t2_s - l3 * c23 * t23_s * t23_s
        cw = -l2 * s2 * t2_s * t2_s - l3 * s23 * t23_s * t23_s
        bu, bw = r_ss - cu, -cw
        t2_ss = (p22 * bu - p12 * bw) / det
        t3_ss = (-p21 * bu + p11 * bw) / det
    q_s = np.stack([t1_s, t2_s, t3_s, -t23_s], axis=-1)
    q_ss = np.stack([t1_ss, t2_ss, t3_ss, -(t2_ss + t3_ss)], axis=-1)
    first: int | None = None
    why = ""
    failed = bad | singular | ~np.isfinite(q_s).all(axis=-1) | ~np.isfinite(q_ss).all(axis=-1)
    if failed.any():
        first = int(np.argmax(failed))
        if bad[first]:
            why = "ik"
        else:
            why = (
                "the arm is singular there (on the base axis or stretched out): "
                "the joint speeds along the line are unbounded"
            )
    return q, q_s, q_ss, first, why


def _numeric_samples(
    arm: Arm, points: FloatArray, rotation: FloatArray | None, q_start: FloatArray
) -> tuple[FloatArray, int | None]:
    # rotation: None, one (3, 3) held, or one (N, 3, 3) per sample
    """IK of every sample for any arm: the batched numerical IK, warm-started.

    One batch call seeds every sample with ``q_start``; from the first sample
    that failed or jumped away from its predecessor (another IK branch), the
    rest are solved again seeded by that predecessor, until every sample
    follows on from the one before. Each pass fixes at least one sample; on a
    short line one or two passes do.

    Returns:
        ``(q, first_bad)``: ``first_bad`` the first sample that did not
        converge, else None.
    """
    count = points.shape[0]
    if rotation is None:
        targets: FloatArray = points
    else:
        targets = np.broadcast_to(np.eye(4), (count, 4, 4)).copy()
        targets[:, :3, :3], targets[:, :3, 3] = rotation, points
    q = np.empty((count, arm.n))
    start, seed = 0, q_start
    while start < count:
        solution = solve_ik(arm, targets[start:], q_near=seed, restarts=0)
        solved, ok = np.array(solution.q), np.asarray(solution.ok)
        before = np.vstack([seed[None, :], solved[:-1]])
        step = np.abs(solved - before).max(axis=-1)
        # A jump: a step far above the line's typical one (a change of branch).
        limit = max(_JUMP, 8.0 * float(np.median(step)))
        bad = ~ok | ~(step <= limit)
        first = int(np.argmax(bad)) if bad.any() else solved.shape[0]
        if first == 0:  # the sample next to a solved one failed or jumped: no way on
            return q, start
        q[start : start + first] = solved[:first]
        start += first
        seed = q[start - 1]
    return q, None


_JUMP = 0.05  # [rad] the smallest step between samples taken for a change of branch


def _generic_path(
    arm: Arm,
    points: FloatArray,
    s: FloatArray,
    q_start: FloatArray,
    turn: tuple[FloatArray, FloatArray] | None,
) -> PathSamples:
    """Numerical IK of the samples; path derivatives by differences in ``s``.

    An arm of six or more joints holds the tool's orientation at q_start's,
    or turns it by ``turn`` (see :func:`turned`); a smaller one controls the
    tool position only.
    """
    rotation: FloatArray | None = None
    if turn is not None:
        rotation = turned(turn, s)
    elif arm.n >= 6:
        rotation = np.array(arm.fk(q_start)[:3, :3])
    q, first = _numeric_samples(arm, points, rotation, q_start)
    if first is not None or q.shape[0] < 3:
        zero = np.zeros_like(q)
        return q, zero, zero, first, "the numerical IK did not converge there"
    q_s = np.gradient(q, s, axis=0, edge_order=2)
    q_ss = np.gradient(q_s, s, axis=0, edge_order=2)
    return q, q_s, q_ss, None, ""


def path(
    arm: Arm,
    points: FloatArray,
    delta: FloatArray,
    s: FloatArray,
    q_start: FloatArray,
    pitch: float,
    turn: tuple[FloatArray, FloatArray] | None = None,
) -> PathSamples:
    """The joints of the samples ``points`` (parameters ``s``) of the line ``p0 + delta s``.

    ``turn`` (``(R0, w)``, any arm but the cucumber arm) turns the tool's
    orientation along the line (see :func:`turned`).
    """
    solver = arm.ik_solver
    if isinstance(solver, ClosedFormIK):  # the paper's closed form, differentiated
        return _cucumber_path(solver, points, delta, q_start, pitch)
    return _generic_path(arm, points, s, q_start, turn)


def branch_jump(q: FloatArray, q_s: FloatArray, s: FloatArray) -> int | None:
    """First sample where q leaves the branch it started on (a jump the path cannot make)."""
    if q.shape[0] < 2:
        return None
    step = np.diff(q, axis=0)
    predicted = 0.5 * (q_s[1:] + q_s[:-1]) * np.diff(s)[:, None]
    jump = np.abs(step - predicted).max(axis=-1) > 1e-3 + 0.5 * np.abs(predicted).max(axis=-1)
    return int(np.argmax(jump)) + 1 if jump.any() else None
