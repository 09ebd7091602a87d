"""The numpy cycloid generator that the compiled kernel replaced: the tests' oracle.

Formerly the body of ``cukekin.motion._cycloid.cycloidal`` (validation left to
the caller, on the calling thread): the half-angle ``tan`` form of the paper's
Eqs. (14)-(19), which the kernel does not use.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from cukekin._typing import FloatArray

__all__ = ["reference_cycloidal"]

_TWO_PI = 2.0 * math.pi


def _profile(
    times: FloatArray, t0: FloatArray, duration: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """s, s'/2 and s''/(4 pi) on the broadcast of ``times`` against the moves."""
    tau = np.subtract(times, t0)
    np.divide(tau, duration, out=tau)
    np.clip(tau, 0.0, 1.0, out=tau)
    h = np.rint(tau)
    np.subtract(tau, h, out=h)
    np.multiply(h, math.pi, out=h)
    np.tan(h, out=h)
    h2 = np.multiply(h, h)
    d = np.add(h2, 1.0)
    np.reciprocal(d, out=d)
    np.multiply(h, d, out=h)  # sin(2 pi tau) / 2
    np.multiply(h2, d, out=h2)  # (1 - cos(2 pi tau)) / 2
    s = np.multiply(h, -1.0 / math.pi, out=d)
    np.add(s, tau, out=s)
    return s, h2, h


def reference_cycloidal(
    q0: FloatArray,
    qf: FloatArray,
    duration: Any,
    t: FloatArray,
    t0: Any = 0.0,
    dtype: Any = np.float64,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """q, dq, ddq of shape ``(B, N, J)`` for q0, qf ``(B, J)`` (or ``(N, J)`` for ``(J,)``)."""
    batched = np.ndim(q0) == 2 or np.ndim(qf) == 2 or np.ndim(duration) == 1 or np.ndim(t0) == 1
    start, goal = np.atleast_2d(q0), np.atleast_2d(qf)
    b = max(start.shape[0], goal.shape[0], np.size(duration), np.size(t0))
    j = max(start.shape[1], goal.shape[1])
    q0_b = np.broadcast_to(start, (b, j))
    goal_b = np.broadcast_to(goal, (b, j))
    t_b = np.broadcast_to(np.asarray(duration, dtype=np.float64), (b,))
    t0_b = np.broadcast_to(np.asarray(t0, dtype=np.float64), (b,))
    delta = goal_b - q0_b
    inv_t = 1.0 / t_b
    vel_scale = delta * inv_t[:, None] * 2.0
    acc_scale = delta * inv_t[:, None] * inv_t[:, None] * (2.0 * _TWO_PI)
    step = delta.copy()
    step -= (q0_b + step) - goal_b
    s, ds, dds = _profile(t[None, :], t0_b[:, None], t_b[:, None])
    q = (step[:, :, None] * s[:, None, :] + q0_b[:, :, None]).astype(dtype)
    dq = (vel_scale[:, :, None] * ds[:, None, :]).astype(dtype)
    ddq = (acc_scale[:, :, None] * dds[:, None, :]).astype(dtype)
    done = (t[None, :] - t0_b[:, None]) >= t_b[:, None]
    q = np.where(done[:, None, :], goal_b[:, :, None].astype(dtype), q)
    views = [a.transpose(0, 2, 1) for a in (q, dq, ddq)]
    if not batched:
        views = [v[0] for v in views]
    return views[0], views[1], views[2]
