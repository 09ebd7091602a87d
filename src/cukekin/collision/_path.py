"""Path checks that guarantee no collision between samples (conservative advancement).

For a straight joint-space interval from ``q_a`` to ``q_b`` no point of shape
``g`` travels farther than ``M_g = W[g] @ |q_b - q_a|`` (:mod:`._bound`), and
the two shapes of a self pair approach each other by at most ``M_a + M_b``.
With ``d`` the clearance minus the margin, every pair stays clear on the first
``d(q_a) / M`` of the interval and on the last ``d(q_b) / M`` of it, ``M`` the
largest of those bounds. An interval with ``d(q_a) + d(q_b) > M`` is therefore
collision-free throughout; any other is split at its midpoint (all splits of a
round in one batch) until every piece is proven free, or a colliding
configuration is found, or a piece is shorter than ``_MIN_STEP`` rad and still
unproven (reported as a collision: the arm grazes the margin there).

Clearances of meshes cost coal far more than yes/no checks, so on an arm with
meshes, before any split, the intervals go through :func:`._sweep.sweep_free` with a slack of
0.4 of their ends' smaller clearance (at most 1 cm, rounded down to a power of
two of it): those it proves are done. The pieces' middles of the others are
then checked at the margin itself (pieces of at least 2 mm of sweep), and the
first that collides is a collision found; what is left is split as above.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._typing import FloatArray
from ._report import CollisionReport
from ._sweep import PathChecker, pieces, quantized_slacks, step_bounds, sweep_free

__all__ = ["OutOfTime", "check_samples"]


class OutOfTime(Exception):
    """A path check given a deadline passed it before it was decided (the planner's)."""


_SEARCH = 1e-3  # [m] the smallest slack whose pieces' middles are searched for a collision
_MIN_STEP = 1e-9  # [rad] an interval shorter than this and still unproven counts as a collision
_MAX_ROUNDS = 64


def _first_colliding_middle(
    checker: PathChecker, qa: FloatArray, qb: FloatArray, slack: FloatArray
) -> tuple[int, float, FloatArray] | None:
    """The first piece middle (by interval, then along it) not free at the margin itself.

    Returns:
        ``(interval, fraction along it, configuration)``, or None.
    """
    if qa.shape[0] == 0:
        return None
    step, fraction, middles = pieces(checker, qa, qb, slack)
    hit = np.flatnonzero(~checker._free(middles, checker.margin))
    if hit.size == 0:
        return None
    k = int(hit[0])  # the pieces are in order of interval, then of fraction
    return int(step[k]), float(fraction[k]), middles[k]


def check_samples(
    checker: PathChecker, q: FloatArray, t: FloatArray, deadline: float | None = None
) -> CollisionReport:
    """Check the straight joint-space path through the rows of ``q`` (N, n) at times ``t`` (N,).

    Raises:
        OutOfTime: ``deadline`` (a ``time.perf_counter()`` value) passed first.
    """

    def in_time() -> None:
        if deadline is not None and time.perf_counter() > deadline:
            raise OutOfTime

    margin = checker.margin
    distance, arm, other = checker._clearance(np.ascontiguousarray(q))
    evaluations = q.shape[0]
    min_clearance = float(distance.min())
    bad = np.flatnonzero(~(distance > margin))
    first_hit = int(bad[0]) if bad.size else q.shape[0]
    # The earliest collision found so far: its time, sample, whether between samples, pair,
    # configuration, clearance [m] and fraction of its interval.
    best: _Hit | None = None
    if bad.size:
        k = first_hit
        pair = checker.pair_names(int(arm[k]), int(other[k]))
        best = _Hit(float(t[k]), k, False, pair, q[k], float(distance[k]), 0.0)
    # Intervals before the first colliding sample: (start sample, s0, s1, qa, qb, da, db).
    count = max(0, min(first_hit, q.shape[0] - 1))
    index: NDArray[np.intp] = np.arange(count)
    s0: FloatArray = np.zeros(count)
    s1: FloatArray = np.ones(count)
    qa, qb = q[:count], q[1 : count + 1]
    da, db = distance[:count] - margin, distance[1 : count + 1] - margin
    # With meshes, the sweep test first; elsewhere clearances are cheap and the splits quick.
    slack = quantized_slacks(0.4 * np.minimum(da, db))
    if not checker._slow_clearance:
        slack[:] = 0.0
    tested = slack > 0.0  # the others (ends within 25 um of the margin) go to the splits
    keep = np.ones(count, dtype=bool)
    keep[tested] = ~sweep_free(checker, qa[tested], qb[tested], slack[tested], deadline)
    in_time()
    index = index[keep]
    s0, s1, qa, qb, da, db, slack = (x[keep] for x in (s0, s1, qa, qb, da, db, slack))
    found = None
    if checker._slow_clearance:
        found = _first_colliding_middle(checker, qa, qb, np.maximum(slack, _SEARCH))
    if found is not None:
        j, fraction, qm = found
        when = float(t[index[j]] + fraction * (t[index[j] + 1] - t[index[j]]))
        if best is None or when < best.time:
            dh, am, om = checker._clearance(qm[None])
            pair = checker.pair_names(int(am[0]), int(om[0]))
            best = _Hit(when, int(index[j]), True, pair, qm, float(dh[0]), fraction)
        evaluations += 1
    for _ in range(_MAX_ROUNDS):
        if index.size == 0:
            break
        covered = da + db > step_bounds(checker, qb - qa)
        keep = ~covered
        if best is not None:  # only what could come before the collision found
            start = t[index] + s0 * (t[np.minimum(index + 1, t.size - 1)] - t[index])
            keep &= start < best.time
        index = index[keep]
        s0, s1, qa, qb, da, db = (x[keep] for x in (s0, s1, qa, qb, da, db))
        if index.size == 0:
            break
        in_time()
        short = np.abs(qb - qa).max(axis=1) < _MIN_STEP
        qm = 0.5 * (qa + qb)
        dm, am, om = checker._clearance(np.ascontiguousarray(qm))
        evaluations += qm.shape[0]
        dm = dm - margin
        sm = 0.5 * (s0 + s1)
        hit = ~(dm > 0.0) | short
        if hit.any():
            times = t[index] + sm * (t[np.minimum(index + 1, t.size - 1)] - t[index])
            times = np.where(hit, times, np.inf)
            j = int(np.argmin(times))
            if best is None or times[j] < best.time:
                pair = checker.pair_names(int(am[j]), int(om[j]))
                best = _Hit(
                    float(times[j]),
                    int(index[j]),
                    True,
                    pair,
                    qm[j],
                    float(dm[j] + margin),
                    float(sm[j]),
                )
        go = ~hit
        index = np.concatenate([index[go], index[go]])
        s0, s1 = np.concatenate([s0[go], sm[go]]), np.concatenate([sm[go], s1[go]])
        qa, qb = np.concatenate([qa[go], qm[go]]), np.concatenate([qm[go], qb[go]])
        da, db = np.concatenate([da[go], dm[go]]), np.concatenate([dm[go], db[go]])
    else:  # rounds exhausted with intervals left: conservatively, a collision at the first
        if index.size:
            j = int(np.argmin(index))
            if best is None or t[index[j]] < best.time:
                d1, a1, o1 = checker._clearance(np.ascontiguousarray(qa[j : j + 1]))
                pair = checker.pair_names(int(a1[0]), int(o1[0]))
                best = _Hit(
                    float(t[index[j]]),
                    int(index[j]),
                    True,
                    pair,
                    qa[j],
                    float(d1[0]),
                    float(s0[j]),
                )
    if best is None:
        return CollisionReport(True, min_clearance, None, None, False, None, None, evaluations)
    # The smallest clearance counts the colliding configuration (at or under the margin).
    return CollisionReport(
        False,
        min(min_clearance, best.clearance),
        best.sample,
        best.time,
        best.between,
        best.pair,
        best.q,  # the report keeps a read-only copy
        evaluations,
        clearance=best.clearance,
        fraction=best.fraction,
    )


@dataclass(frozen=True)
class _Hit:
    """A collision found: time, sample, between samples, pair, q, clearance [m], fraction."""

    time: float
    sample: int
    between: bool
    pair: tuple[str, str]
    q: FloatArray
    clearance: float
    fraction: float
