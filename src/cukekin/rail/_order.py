"""The harvest order at one stop: a small travelling-salesman tour from home and back.

Node 0 is the arm's home, nodes 1..n the stop's fruit (their approach lines'
far ends); ``cost[a, b]`` is the time-optimal move's duration from a to b.
Each fruit's own line, cut and retreat take the same time in any order, so the
order that minimises the stop's time is the shortest tour through the nodes.
Up to :data:`EXACT_FRUIT` fruit it is found exactly by Held-Karp dynamic
programming (``O(2^n n^2)``); beyond, by nearest neighbour then 2-opt until no
exchange of two edges shortens the tour (a local optimum, not a proven one).
"""

from __future__ import annotations

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import ArrayLike, FloatArray, IntArray
from .._validate import as_float_array, as_int

__all__ = ["EXACT_FRUIT", "harvest_order", "tour_cost"]

EXACT_FRUIT = 12
"""Stops with at most this many fruit are ordered exactly (Held-Karp)."""


def tour_cost(cost: FloatArray, order: ArrayLike) -> float:
    """The duration [s] of home -> ``order`` (fruit nodes 1..n) -> home."""
    path = np.concatenate([[0], np.asarray(order, dtype=np.int64), [0]])
    return float(cost[path[:-1], path[1:]].sum())


def _held_karp(cost: FloatArray) -> IntArray:
    n = cost.shape[0] - 1
    full = 1 << n
    best = np.full((full, n), np.inf)
    parent = np.full((full, n), -1, dtype=np.int64)
    best[1 << np.arange(n), np.arange(n)] = cost[0, 1:]
    inner = cost[1:, 1:]
    for mask in range(1, full):
        row = best[mask]
        if not np.isfinite(row).any():
            continue
        # Extend the paths ending at each j in mask by a fruit k not in mask.
        out = np.array([(mask >> k) & 1 == 0 for k in range(n)])
        if not out.any():
            continue
        through = row[:, None] + inner  # (j, k)
        j = np.argmin(through, axis=0)
        value = through[j, np.arange(n)]
        for k in np.flatnonzero(out):
            nxt = mask | (1 << int(k))
            if value[k] < best[nxt, k]:
                best[nxt, k] = value[k]
                parent[nxt, k] = j[k]
    last = int(np.argmin(best[full - 1] + cost[1:, 0]))
    order = []
    mask = full - 1
    while last >= 0:
        order.append(last + 1)
        previous = int(parent[mask, last])
        mask &= ~(1 << last)
        last = previous
    return np.array(order[::-1], dtype=np.int64)


def _two_opt(cost: FloatArray) -> IntArray:
    n = cost.shape[0] - 1
    order = [0]
    left = set(range(1, n + 1))
    while left:  # nearest neighbour from home
        here = order[-1]
        nxt = min(left, key=lambda k: (cost[here, k], k))
        order.append(nxt)
        left.remove(nxt)
    tour = np.array([*order, 0], dtype=np.int64)
    improved = True
    while improved:
        improved = False
        for i in range(1, tour.size - 2):
            a, b = tour[i - 1], tour[i]
            # Reverse tour[i..k]: edges (a, b), (c, d) become (a, c), (b, d); costs may be
            # asymmetric,
            # so the reversed inner path is priced in full.
            for k in range(i + 1, tour.size - 1):
                c, d = tour[k], tour[k + 1]
                inner = tour[i : k + 1]
                old = cost[a, b] + cost[c, d] + cost[inner[:-1], inner[1:]].sum()
                new = cost[a, c] + cost[b, d] + cost[inner[1:], inner[:-1]].sum()
                if new < old - 1e-12:
                    tour[i : k + 1] = inner[::-1]
                    improved = True
                    a, b = tour[i - 1], tour[i]
    return tour[1:-1]


def harvest_order(cost: ArrayLike, *, exact_limit: int = EXACT_FRUIT) -> IntArray:
    """The fruit order (nodes 1..n) of the shortest tour from home (node 0) and back.

    Args:
        cost: Move durations [s] between nodes, shape ``(n + 1, n + 1)``,
            finite and >= 0 (node 0: home).
        exact_limit: Held-Karp up to this many fruit (at most 16), 2-opt beyond.

    Returns:
        The fruit nodes in harvest order, shape ``(n,)``.

    Raises:
        InvalidArgumentError: ``cost`` not square, negative or not finite.

    Example:
        >>> import numpy as np
        >>> x = np.array([0.0, 3.0, 1.0, 2.0])  # home at 0, fruit on a line
        >>> harvest_order(np.abs(x[:, None] - x[None, :])).tolist()
        [2, 3, 1]
    """
    c = as_float_array(cost, "cost")
    if c.ndim != 2 or c.shape[0] != c.shape[1] or c.shape[0] == 0:
        raise InvalidArgumentError(
            "cost", "a square matrix (n + 1, n + 1), node 0 home", f"shape {c.shape}"
        )
    if not (c >= 0).all():
        raise InvalidArgumentError("cost", "durations >= 0", "a negative one")
    limit = as_int(exact_limit, "exact_limit", minimum=0, maximum=16)
    n = c.shape[0] - 1
    if n <= 1:
        return np.arange(1, n + 1, dtype=np.int64)
    return _held_karp(c) if n <= limit else _two_opt(c)
