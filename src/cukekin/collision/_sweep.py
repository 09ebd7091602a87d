"""What a path check needs of a checker, the sweep bounds of a step, and steps proven by slack.

A straight joint-space step ``dq`` moves no point of shape ``g`` farther than
``M_g = W[g] @ |dq|`` (:mod:`._bound`). A self pair's distance depends only on
the joints on one of its two chains and not the other (a joint on both moves
the two shapes rigidly together), so its shapes approach each other by at most
``M_p = W_p @ |dq|``, ``W_p`` the two rows summed without those common joints
(:func:`._bound.pair_weights`: the gripper against ``wrist_1_link`` moves with the two
last wrist joints only). :func:`step_bounds` is the largest of these.

:func:`sweep_free` proves steps free without distances: a step of bound ``M``
is cut into ``N = ceil(M / (2 s))`` pieces and the middle of each is checked
with, for every pair, the margin plus its own slack ``M_pair / (2 N)`` (at most
``s``). Every configuration of a piece lies within that slack of its middle in
how far the pair approaches, and a distance changes by no more than that, so
each pair keeps the margin. A step that fails may still be free (it passes
within the slack of the margin): the callers then decide with exact clearances
(:mod:`._path`) or reject it (the planner).
"""

from __future__ import annotations

import time
from typing import Any, Protocol

import numpy as np

from .._typing import BoolArray, FloatArray

__all__ = [
    "SLACK",
    "PathChecker",
    "pieces",
    "quantized_slacks",
    "step_bounds",
    "sweep_free",
]

# [m] added to the slack: coal's yes/no answers come from GJK runs of ~1e-6 m tolerance.
_GJK_SLACK = 1e-5
SLACK = 0.01  # [m] the largest slack of the sweep test
_MIN_SLACK = SLACK * 2.0**-10  # [m] below this no test (0)


class PathChecker(Protocol):
    """What a path check needs of a checker (:class:`~cukekin.CollisionChecker` has it)."""

    _pair_columns: tuple[Any, Any]

    @property
    def margin(self) -> float:
        """Clearance [m] a free configuration keeps."""

    @property
    def self_collision(self) -> bool:
        """Whether the arm's own pairs are checked."""

    @property
    def _slow_clearance(self) -> bool:
        """Whether clearances cost far more than yes/no checks (meshes)."""

    def motion_weights(self) -> FloatArray:
        """Sweep bounds, shape ``(S, n)``: shape ``g`` moves at most ``W[g] @ |dq|`` [m]."""

    def _pair_weights(self) -> FloatArray:
        """Sweep bounds of the self pairs, shape ``(P, n)`` (:func:`._bound.pair_weights`)."""

    def _clearance(self, q: FloatArray) -> tuple[FloatArray, Any, Any]:
        """Clearance [m] of each row of ``q`` (B, n) and its pair (the core's codes)."""

    def _free(self, q: FloatArray, margin: float) -> BoolArray:
        """Whether each row of ``q`` (B, n) keeps ``margin`` [m]."""

    def _free_extra(self, q: FloatArray, extra: FloatArray) -> BoolArray:
        """Whether each row of ``q`` (B, n) keeps the margin plus ``extra`` (B, S + P) [m]."""

    def pair_names(self, arm: int, other: int) -> tuple[str, str]:
        """Names of a pair in the core's codes."""


def _bounds(checker: PathChecker, delta: FloatArray) -> FloatArray:
    """Per step ``delta`` (K, n): each shape's sweep, then each self pair's, shape (K, S + P)."""
    moved = np.abs(delta)
    per_shape = moved @ checker.motion_weights().T
    if not checker.self_collision:
        return np.hstack([per_shape, np.zeros((delta.shape[0], checker._pair_columns[0].size))])
    return np.hstack([per_shape, moved @ checker._pair_weights().T])


def step_bounds(checker: PathChecker, delta: FloatArray) -> FloatArray:
    """The largest displacement bound [m] of each step ``delta`` (K, n), shape ``(K,)``."""
    every = _bounds(checker, delta)
    result: FloatArray = every.max(axis=1) if every.shape[1] else np.zeros(delta.shape[0])
    return result


def quantized_slacks(wanted: FloatArray) -> FloatArray:
    """Slacks [m] at most ``wanted`` and ``SLACK``: ``SLACK`` over a power of two, or 0.

    Few distinct values, so that the core's batches are few; 0 where ``wanted``
    is below ``SLACK / 1024`` (or not a number): no test for that step.
    """
    capped = np.minimum(np.asarray(wanted, dtype=np.float64), SLACK)
    with np.errstate(divide="ignore", invalid="ignore"):
        halvings = np.nan_to_num(np.ceil(np.log2(SLACK / capped)))
    slack: FloatArray = np.where(capped >= _MIN_SLACK, SLACK * 2.0**-halvings, 0.0)
    return slack


def pieces(
    checker: PathChecker, qa: FloatArray, qb: FloatArray, slack: FloatArray | float
) -> tuple[Any, FloatArray, FloatArray]:
    """The middles of the pieces of each step ``qa[k] -> qb[k]`` (K, n) for ``slack`` [m] > 0.

    Returns:
        ``(step, fraction, middles)``: per piece, its step's index (ascending),
        where its middle lies along the step (0 to 1) and its configuration.
    """
    step, fraction, middles, _ = _pieces(checker, qa, qb, slack)
    return step, fraction, middles


def _pieces(
    checker: PathChecker, qa: FloatArray, qb: FloatArray, slack: FloatArray | float
) -> tuple[Any, FloatArray, FloatArray, FloatArray]:
    """:func:`pieces` and each piece's slack per pair [m], shape ``(pieces, S + P)``."""
    every = _bounds(checker, qb - qa)
    bound = every.max(axis=1) if every.shape[1] else np.zeros(qa.shape[0])
    count = np.maximum(1, np.ceil(bound / (2.0 * np.asarray(slack)))).astype(np.int64)
    step = np.repeat(np.arange(qa.shape[0]), count)
    first = np.cumsum(count) - count
    fraction = (np.arange(step.size) - first[step] + 0.5) / count[step]
    middles = np.ascontiguousarray(qa[step] + fraction[:, None] * (qb - qa)[step])
    own = every / (2.0 * count[:, None])  # a pair's sweep over half a piece
    return step, fraction, middles, own[step]


_CHUNK = 2048  # pieces per batch of the core when a deadline is given


def sweep_free(
    checker: PathChecker,
    qa: FloatArray,
    qb: FloatArray,
    slack: FloatArray | float,
    deadline: float | None = None,
) -> BoolArray:
    """Whether each step ``qa[k] -> qb[k]`` (K, n) is proven free with ``slack`` [m] > 0.

    All the steps' pieces go to the core in one batch (with a ``deadline``, in
    batches of 2048 pieces, and the steps whose pieces are not all reached by
    then are not proven). True proves the whole step free (the margin kept); False says
    only that some piece's middle comes within ``slack`` of the margin (or
    its slack is 0, or the deadline came first). ``slack``: a float or one
    per step; ``deadline``: a ``time.perf_counter()`` value.
    """
    slacks = np.broadcast_to(np.asarray(slack, dtype=np.float64), qa.shape[:1])
    result: BoolArray = np.zeros(qa.shape[0], dtype=bool)
    tested = np.flatnonzero(slacks > 0.0)  # no slack: nothing proven
    if tested.size == 0:
        return result
    step, _, middles, own = _pieces(checker, qa[tested], qb[tested], slacks[tested])
    starts = np.flatnonzero(np.diff(step, prepend=-1))
    if deadline is None:
        free = checker._free_extra(middles, np.ascontiguousarray(own + _GJK_SLACK))
        result[tested] = np.logical_and.reduceat(free, starts)
        return result
    free = np.zeros(step.size, dtype=bool)  # the pieces not reached stay unproven
    done = 0
    while done < step.size and time.perf_counter() <= deadline:
        end = min(step.size, done + _CHUNK)
        free[done:end] = checker._free_extra(
            np.ascontiguousarray(middles[done:end]),
            np.ascontiguousarray(own[done:end] + _GJK_SLACK),
        )
        done = end
    result[tested] = np.logical_and.reduceat(free, starts)
    return result
