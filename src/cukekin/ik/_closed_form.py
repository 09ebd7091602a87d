"""The paper's closed-form inverse kinematics, vectorised and numerically careful.

With the wrist constraint theta2 + theta3 + theta4 = pitch (the paper: pitch = 0,
the tool horizontal), the tool point is

    r = l2 cos t2 + l3 cos(t2 + t3) + l4 cos(pitch),   x = r cos t1,  y = r sin t1,
    z = l1 + l2 sin t2 + l3 sin(t2 + t3) + l4 sin(pitch).

Inverting, as the paper does by pre-multiplying with A_1^-1:

* theta1 = atan2(y, x) (element (3,4)); the back branch is theta1 + pi, r -> -r.
* The wrist point (u, w) = (r - l4 cos pitch, z - l1 - l4 sin pitch) is a planar
  two-link problem (elements (1,4) and (2,4)). With rho^2 = u^2 + w^2,
  L = l2 + l3 and D = l2 - l3::

      cos t3 = (rho^2 - l2^2 - l3^2) / (2 l2 l3)
      sin t3 = -+ sqrt((L^2 - rho^2) (rho^2 - D^2)) / (2 l2 l3)

  The product form of sin t3 keeps its precision as the elbow straightens
  (no 1 - cos^2, no acos near 1), and theta3 = atan2(sin t3, cos t3).
* theta2 = atan2(w, u) - atan2(l3 sin t3, l2 + l3 cos t3), folded into one
  atan2 by the angle-difference identity.
* theta4 = pitch - theta2 - theta3.

No sine or cosine of a computed angle is ever taken, ``hypot`` is avoided (it
is several times slower than ``sqrt`` of a sum of squares and the values never
approach overflow for finite targets of a real arm), and all the work is done
in place on cache-sized chunks spread over the cores.
"""

from __future__ import annotations

import functools
import math
import threading
from typing import NamedTuple, cast

import numpy as np

from .._parallel import CHUNK, for_each_chunk
from .._typing import BoolArray, FloatArray, Int8Array
from ._solution import IKStatus

__all__ = ["BRANCHES", "Geometry", "solve", "solve_all", "solve_one"]

BRANCHES: tuple[tuple[int, int], ...] = ((1, -1), (1, 1), (-1, -1), (-1, 1))
"""``(waist, elbow)`` signs of the four branches, in the default order of
preference: waist +1 is theta1 = atan2(y, x), -1 is theta1 + pi; elbow -1 is
theta3 <= 0 (the paper's, elbow up), +1 is theta3 >= 0."""

LIMIT_TOLERANCE = 64.0 * float(np.finfo(np.float64).eps)
"""[rad] An angle this close outside a limit is rounding, not a violation: it is
clipped onto the limit (the IK's own error is a few ulp)."""

REACH_TOLERANCE = 8.0 * float(np.finfo(np.float64).eps)
"""Relative: a wrist point this far past full stretch, as a fraction of
(l2 + l3)^2, is on the boundary (rounding of its own FK), not out of reach."""

_ALL_FOUR = np.frombuffer(b"\x01\x01\x01\x01", dtype=np.uint32)[0]
_OK = np.int8(IKStatus.OK)
_SINGULAR = np.int8(IKStatus.SINGULAR)
_OUT = np.int8(IKStatus.OUT_OF_REACH)
_LIMIT = np.int8(IKStatus.JOINT_LIMIT)
_NONFINITE = np.int8(IKStatus.NON_FINITE)


class Geometry(NamedTuple):
    """Lengths [m] and joint limits [rad] of the cucumber arm."""

    l1: float
    l2: float
    l3: float
    l4: float
    lower: tuple[float, float, float, float]
    upper: tuple[float, float, float, float]


class _Scratch:
    """Per-thread work buffers for chunks of up to ``m`` rows (~130 bytes a row).

    The solver's whole working set: a call allocates nothing else in
    proportion to its batch, beyond its outputs.
    """

    def __init__(self, m: int, geometry: Geometry) -> None:
        self.m = m
        self.f = np.empty((8, m))
        # The limit check reuses the first 4m doubles of f (free by then).
        self.flat = self.f.reshape(-1)
        self.flat_bool = np.empty((m, 4), dtype=np.bool_)
        lower = np.asarray(geometry.lower)
        upper = np.asarray(geometry.upper)
        self.mid = np.tile((lower + upper) / 2.0, m)
        self.half = np.tile((upper - lower) / 2.0, m)
        self.lower = lower
        self.upper = upper

    @property
    def nbytes(self) -> int:
        """Bytes held."""
        return int(self.f.nbytes + self.flat_bool.nbytes + self.mid.nbytes + self.half.nbytes)


_local = threading.local()


def _scratch(m: int, geometry: Geometry) -> _Scratch:
    """This thread's buffers for at least ``m`` rows (sized to whole chunks)."""
    cache: dict[Geometry, _Scratch] = _local.__dict__.setdefault("cache", {})
    scratch = cache.get(geometry)
    if scratch is None or scratch.m < m:
        if len(cache) > 8:
            cache.clear()
        scratch = cache[geometry] = _Scratch(max(m, CHUNK), geometry)
    return scratch


def _branch(
    t: FloatArray,
    g: Geometry,
    pitch: float,
    waist: int,
    elbow: int,
    q: FloatArray,
    s: _Scratch,
    clamp: bool = False,
) -> FloatArray:
    """Solve one branch for rows ``t`` (m, 3) into ``q`` (m, 4), in place.

    Rows out of reach get NaN in theta2..theta4. With ``clamp``, a wrist point
    beyond full stretch by rounding only (within :data:`REACH_TOLERANCE`) is
    put on it (elbow straight). Returns ``x^2 + y^2`` (a view of scratch).
    """
    with np.errstate(over="ignore", invalid="ignore"):  # huge or non-finite rows
        return _branch_math(t, g, pitch, waist, elbow, q, s, clamp)


def _branch_math(
    t: FloatArray,
    g: Geometry,
    pitch: float,
    waist: int,
    elbow: int,
    q: FloatArray,
    s: _Scratch,
    clamp: bool,
) -> FloatArray:
    m = t.shape[0]
    x, y, z = t[:, 0], t[:, 1], t[:, 2]
    r2, tmp, u, w, rho2, c3, s3, a = s.f[:, :m]
    np.multiply(x, x, out=r2)
    np.multiply(y, y, out=tmp)
    np.add(r2, tmp, out=r2)
    if waist > 0:
        np.arctan2(y, x, out=q[:, 0])
    else:  # theta1 + pi, wrapped into (-pi, pi]
        np.negative(y, out=tmp)
        np.negative(x, out=u)
        np.arctan2(tmp, u, out=q[:, 0])
    np.sqrt(r2, out=u)
    l4c, l4s = g.l4 * math.cos(pitch), g.l4 * math.sin(pitch)
    if waist > 0:
        np.subtract(u, l4c, out=u)
    else:
        np.add(u, l4c, out=u)
        np.negative(u, out=u)
    np.subtract(z, g.l1 + l4s, out=w)
    np.multiply(u, u, out=rho2)
    np.multiply(w, w, out=tmp)
    np.add(rho2, tmp, out=rho2)
    # cos t3 and sin t3, both scaled by 2 l2 l3 (atan2 does not mind).
    np.subtract(rho2, g.l2 * g.l2 + g.l3 * g.l3, out=c3)
    np.subtract((g.l2 + g.l3) ** 2, rho2, out=s3)
    np.subtract(rho2, (g.l2 - g.l3) ** 2, out=tmp)
    np.multiply(s3, tmp, out=s3)
    if clamp:
        # rho^2 a few ulp past (l2 +- l3)^2 is the straight (or folded) elbow.
        scale = REACH_TOLERANCE * (g.l2 + g.l3) ** 2 * (4.0 * g.l2 * g.l3)
        s3[(s3 < 0.0) & (s3 >= -scale)] = 0.0
    np.sqrt(s3, out=s3)  # NaN where out of reach
    # theta2 = atan2(w, u) - atan2(b, a), with (a, b) = (l2 + l3 cos t3, l3 sin t3)
    # scaled by 2 l2 l3 as well: a = rho2 + l2^2 - l3^2, b = elbow * s3.
    np.add(rho2, g.l2 * g.l2 - g.l3 * g.l3, out=a)
    np.multiply(w, a, out=rho2)
    np.multiply(u, s3, out=tmp)
    if elbow < 0:
        np.add(rho2, tmp, out=rho2)  # w a - u b
    else:
        np.subtract(rho2, tmp, out=rho2)
    np.multiply(u, a, out=a)
    np.multiply(w, s3, out=tmp)
    if elbow < 0:
        np.subtract(a, tmp, out=a)  # u a + w b
    else:
        np.add(a, tmp, out=a)
    np.arctan2(rho2, a, out=q[:, 1])
    np.arctan2(s3, c3, out=tmp)  # |t3|
    if elbow < 0:
        np.negative(tmp, out=q[:, 2])
        np.subtract(tmp, q[:, 1], out=q[:, 3])  # t4 = pitch - t2 - t3
    else:
        q[:, 2] = tmp
        np.add(tmp, q[:, 1], out=q[:, 3])
        np.negative(q[:, 3], out=q[:, 3])
    if pitch != 0.0:
        np.add(q[:, 3], pitch, out=q[:, 3])
    return cast(FloatArray, r2)


def _on_axis(r2: FloatArray, q: FloatArray, theta1: float, waist: int) -> BoolArray | None:
    """Rows on the base axis (x^2 + y^2 == 0); their theta1 is set to the chosen value."""
    axis = r2 == 0.0
    if not axis.any():
        return None
    q[axis, 0] = theta1 if waist > 0 else math.remainder(theta1 + math.pi, 2 * math.pi)
    return cast(BoolArray, axis)


def _limits(q: FloatArray, s: _Scratch) -> BoolArray:
    """Rows with a joint outside its limits, or NaN (out of reach).

    The exact test runs over every row; the tolerance and clipping of
    :data:`LIMIT_TOLERANCE` only over the rare rows that fail it.
    """
    m = q.shape[0]
    flat = q.reshape(-1)
    work = s.flat[: 4 * m]
    good = s.flat_bool[:m]
    np.subtract(flat, s.mid[: 4 * m], out=work)
    np.abs(work, out=work)
    np.less_equal(work, s.half[: 4 * m], out=good.reshape(-1))  # False for NaN
    outside = good.view(np.uint32).reshape(m) != _ALL_FOUR
    rows = np.flatnonzero(outside)
    if rows.size:
        sub = q[rows]
        with np.errstate(invalid="ignore"):
            excess = np.maximum(s.lower[:4] - sub, sub - s.upper[:4])
            outside[rows] = ~(excess <= LIMIT_TOLERANCE).all(axis=1)
        q[rows] = np.clip(sub, s.lower[:4], s.upper[:4])
    return cast(BoolArray, outside)


def _finish(t: FloatArray, q: FloatArray, status: Int8Array, failed: BoolArray) -> None:
    """Status codes of the rows that failed, NaN in their angles."""
    rows = np.flatnonzero(failed)
    if rows.size:
        finite = np.isfinite(t[rows]).all(axis=1)
        reach = ~np.isnan(q[rows]).any(axis=1)
        status[rows] = np.where(~finite, _NONFINITE, np.where(reach, _LIMIT, _OUT))
        q[rows] = np.nan


def _default_chunk(
    t: FloatArray,
    g: Geometry,
    pitch: float,
    q: FloatArray,
    status: Int8Array,
) -> None:
    """Paper's branch first; the other branches only for rows it cannot serve."""
    s = _scratch(t.shape[0], g)
    r2 = _branch(t, g, pitch, 1, -1, q, s)
    axis = _on_axis(r2, q, min(max(0.0, g.lower[0]), g.upper[0]), 1)
    failed = _limits(q, s)
    status[:] = _OK
    if axis is not None:
        status[axis] = _SINGULAR
    retry = np.flatnonzero(failed)
    if retry.size:
        sub_q, sub_status = _all_rows(t[retry], g, pitch, None)
        pick = _pick(sub_q, sub_status, None)
        rows = np.arange(retry.size)
        q[retry] = sub_q[rows, pick]
        status[retry] = sub_status[rows, pick]


def _all_rows(
    t: FloatArray, g: Geometry, pitch: float, theta1: float | None
) -> tuple[FloatArray, np.ndarray]:
    """Every branch for a modest number of rows: q (m, 4, 4), status (m, 4)."""
    m = t.shape[0]
    q = np.empty((m, 4, 4))
    status = np.empty((m, 4), dtype=np.int8)
    s = _Scratch(m, g)
    default = min(max(0.0, g.lower[0]), g.upper[0]) if theta1 is None else theta1
    for b, (waist, elbow) in enumerate(BRANCHES):
        qb = np.empty((m, 4))
        r2 = _branch(t, g, pitch, waist, elbow, qb, s, clamp=True)
        axis = _on_axis(r2, qb, default, waist)
        failed = _limits(qb, s)
        sb = np.full(m, _OK, dtype=np.int8)
        if axis is not None:
            sb[axis] = _SINGULAR
        _finish(t, qb, sb, failed)
        q[:, b] = qb
        status[:, b] = sb
    return q, status


def _pick(q: FloatArray, status: np.ndarray, q_near: FloatArray | None) -> np.ndarray:
    """Index of the chosen branch per row: first valid, or nearest ``q_near``."""
    valid = status <= _SINGULAR
    if q_near is None:
        cost = np.where(valid, np.arange(4.0), np.inf)
    else:
        with np.errstate(over="ignore", invalid="ignore"):  # far-off q_near: inf cost
            cost = np.where(valid, ((q - q_near[:, None, :]) ** 2).sum(axis=-1), np.inf)
    pick = np.argmin(cost, axis=1)
    # A row with no solution reports its most informative branch status.
    none = ~valid.any(axis=1)
    if none.any():
        limit = (status[none] == _LIMIT).any(axis=1)
        pick[none] = np.where(limit, np.argmax(status[none] == _LIMIT, axis=1), 0)
    return cast(np.ndarray, pick)


def solve(
    g: Geometry, target: FloatArray, pitch: float, q_near: FloatArray | None
) -> tuple[FloatArray, np.ndarray]:
    """Default-branch IK of a batch.

    Args:
        g: Geometry.
        target: Tool positions [m], shape ``(..., 3)``, any values.
        pitch: theta2 + theta3 + theta4 [rad].
        q_near: None, or configurations [rad] broadcastable to ``(..., 4)``.

    Returns:
        ``q`` shape ``(..., 4)`` and int8 ``status`` shape ``(...)``.
    """
    batch = target.shape[:-1]
    flat = target.reshape(-1, 3)
    rows = flat.shape[0]
    q = np.empty((rows, 4))
    status = np.empty(rows, dtype=np.int8)
    if q_near is None:

        def kernel(lo: int, hi: int) -> None:
            _default_chunk(flat[lo:hi], g, pitch, q[lo:hi], status[lo:hi])

        for_each_chunk(rows, kernel)
    else:
        near = np.broadcast_to(q_near, (*batch, 4)).reshape(-1, 4)

        def kernel(lo: int, hi: int) -> None:
            # The free waist angle on the base axis follows q_near, per row:
            # only those rare rows need the per-row value.
            sub_q, sub_status = _all_rows(flat[lo:hi], g, pitch, None)
            chunk = flat[lo:hi]
            axis = np.flatnonzero(chunk[:, 0] ** 2 + chunk[:, 1] ** 2 == 0.0)
            for row in axis:
                theta1 = min(max(float(near[lo + row, 0]), g.lower[0]), g.upper[0])
                one_q, one_s = _all_rows(flat[lo + row : lo + row + 1], g, pitch, theta1)
                sub_q[row], sub_status[row] = one_q[0], one_s[0]
            pick = _pick(sub_q, sub_status, near[lo:hi])
            idx = np.arange(hi - lo)
            q[lo:hi] = sub_q[idx, pick]
            status[lo:hi] = sub_status[idx, pick]

        for_each_chunk(rows, kernel)
    return q.reshape(*batch, 4), status.reshape(batch)


def solve_all(g: Geometry, target: FloatArray, pitch: float) -> tuple[FloatArray, np.ndarray]:
    """All four branches: ``q`` shape ``(..., 4, 4)``, ``status`` ``(..., 4)``."""
    batch = target.shape[:-1]
    flat = target.reshape(-1, 3)
    rows = flat.shape[0]
    q = np.empty((rows, 4, 4))
    status = np.empty((rows, 4), dtype=np.int8)

    def kernel(lo: int, hi: int) -> None:
        q[lo:hi], status[lo:hi] = _all_rows(flat[lo:hi], g, pitch, None)

    for_each_chunk(rows, kernel)
    return q.reshape(*batch, 4, 4), status.reshape(*batch, 4)


class _Constants(NamedTuple):
    """Geometry-derived numbers of the scalar path."""

    l1: float
    l4: float
    k0: float  # l2^2 + l3^2
    full2: float  # (l2 + l3)^2
    fold2: float  # (l2 - l3)^2
    ab: float  # l2^2 - l3^2
    clamp: float  # -REACH_TOLERANCE scale of S^2
    lower_tol: tuple[float, ...]
    upper_tol: tuple[float, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]


@functools.lru_cache(maxsize=64)
def constants(g: Geometry) -> _Constants:
    """Numbers the scalar path needs, derived once per geometry."""
    full2 = (g.l2 + g.l3) ** 2
    return _Constants(
        g.l1,
        g.l4,
        g.l2 * g.l2 + g.l3 * g.l3,
        full2,
        (g.l2 - g.l3) ** 2,
        g.l2 * g.l2 - g.l3 * g.l3,
        -REACH_TOLERANCE * full2 * (4.0 * g.l2 * g.l3),
        tuple(v - LIMIT_TOLERANCE for v in g.lower),
        tuple(v + LIMIT_TOLERANCE for v in g.upper),
        g.lower,
        g.upper,
    )


_NAN4 = (math.nan,) * 4


def _one_branch(
    c: _Constants,
    x: float,
    y: float,
    z: float,
    pitch: float,
    waist: int,
    elbow: int,
    theta1: float,
) -> tuple[tuple[float, ...], int]:
    """Scalar twin of :func:`_branch` plus the limit check, for single targets."""
    r2 = x * x + y * y
    on_axis = r2 == 0.0
    if on_axis:
        t1 = theta1 if waist > 0 else math.remainder(theta1 + math.pi, 2 * math.pi)
    else:
        t1 = math.atan2(y, x) if waist > 0 else math.atan2(-y, -x)
    r = math.sqrt(r2)
    if pitch == 0.0:
        l4c, l4s = c.l4, 0.0
    else:
        l4c, l4s = c.l4 * math.cos(pitch), c.l4 * math.sin(pitch)
    u = (r - l4c) if waist > 0 else -(r + l4c)
    w = z - (c.l1 + l4s)
    rho2 = u * u + w * w
    c3 = rho2 - c.k0
    s3sq = (c.full2 - rho2) * (rho2 - c.fold2)
    if c.clamp <= s3sq < 0.0:
        s3sq = 0.0
    if not s3sq >= 0.0:
        return _NAN4, _OUT_INT
    s3 = math.sqrt(s3sq)
    a = rho2 + c.ab
    b = s3 if elbow > 0 else -s3
    t2 = math.atan2(w * a - u * b, u * a + w * b)
    t3 = math.atan2(b, c3)
    q: tuple[float, ...] = (t1, t2, t3, pitch - (t2 + t3))
    lo, hi = c.lower, c.upper
    if not (
        lo[0] <= t1 <= hi[0]
        and lo[1] <= t2 <= hi[1]
        and lo[2] <= t3 <= hi[2]
        and lo[3] <= q[3] <= hi[3]
    ):
        lo, hi = c.lower_tol, c.upper_tol
        if not (
            lo[0] <= t1 <= hi[0]
            and lo[1] <= t2 <= hi[1]
            and lo[2] <= t3 <= hi[2]
            and lo[3] <= q[3] <= hi[3]
        ):
            return _NAN4, _LIMIT_INT
        # Outside by rounding only: clip onto the true limits.
        q = tuple(min(max(v, a_), b_) for v, a_, b_ in zip(q, c.lower, c.upper, strict=True))
    return q, (_SINGULAR_INT if on_axis else _OK_INT)


_OK_INT, _SINGULAR_INT, _OUT_INT, _LIMIT_INT, _NONFINITE_INT = (int(v) for v in IKStatus)


def solve_one(
    c: _Constants,
    x: float,
    y: float,
    z: float,
    pitch: float,
    q_near: tuple[float, ...] | None,
) -> tuple[tuple[float, ...], int]:
    """Default-branch IK of one target, in plain floats (no numpy overhead)."""
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        return _NAN4, _NONFINITE_INT
    if q_near is None:
        theta1 = min(max(0.0, c.lower[0]), c.upper[0])
    else:
        theta1 = min(max(q_near[0], c.lower[0]), c.upper[0])
    best: tuple[float, ...] | None = None
    best_cost = math.inf
    best_code = _OK_INT
    worst = _OUT_INT
    for waist, elbow in BRANCHES:
        q, code = _one_branch(c, x, y, z, pitch, waist, elbow, theta1)
        if code <= _SINGULAR_INT:
            if q_near is None:
                return q, code
            cost = sum((qi - ni) ** 2 for qi, ni in zip(q, q_near, strict=True))
            if cost < best_cost:
                best, best_cost, best_code = q, cost, code
        elif code == _LIMIT_INT:
            worst = code
    if best is not None:
        return best, best_code
    return _NAN4, worst
