"""Where to stop: the fewest stops that cover the reachable fruit, or the least total time.

*Fewest stops* is set cover: stop ``j`` covers the fruit it reaches. Exactly,
it is the integer program ``min sum x_j`` subject to ``sum_{j reaches i} x_j
>= 1`` for every reachable fruit ``i``, ``x`` binary, solved by HiGHS through
``scipy.optimize.milp`` (the ``rail`` extra). The greedy (take the stop that
covers the most fruit not yet covered, until none is left) uses at most
``H(d) * OPT <= (ln d + 1) * OPT`` stops, ``d`` the most fruit one stop covers
and ``H`` the harmonic number (Johnson 1974, Chvatal 1979).

*Least time* adds what a grower pays for: each stop costs ``stop_time`` (brake,
settle, locate) plus the arm's trip from home to its nearest line and back
(``f_j``), and each fruit its service there (the approach line, the cut, the
retreat: ``c_ij``); the moves between a stop's lines are left out, so this is a
lower bound of the stops' tours, which :func:`cukekin.plan_row` then orders
(and where the fewest stops' plan turns out faster, keeps that one). The
travel along the row (from the rail's ``s_min`` to ``s_max`` at the vehicle's
speed) is the same for every choice, and is added to the total. Exactly, it is
the facility-location program ``min sum f_j x_j + sum c_ij y_ij`` subject to
``sum_j y_ij = 1``, ``y_ij <= x_j``; greedily, the stop with the least cost per
newly covered fruit is taken until every fruit is covered, then each fruit goes
to its cheapest chosen stop. The two objectives differ where one more stop saves
more time at the fruit than it costs.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from .._errors import CukekinError, InvalidArgumentError, MissingDependency
from .._typing import FloatArray, IntArray
from .._validate import as_float, frozen
from ._fields import integers
from ._table import RowReach

__all__ = [
    "CoverMethod",
    "CoverObjective",
    "StopChoice",
    "choose_stops",
    "greedy_bound",
    "harmonic",
]

CoverMethod = Literal["auto", "exact", "greedy"]
CoverObjective = Literal["stops", "time"]
EXACT_LIMIT = 200_000  # reachable pairs above which "auto" takes the greedy
STOP_TIME = 3.0  # [s] default cost of one stop: brake, settle, locate the fruit, start again
SPEED = 0.3  # [m/s] default vehicle speed on the rail


def harmonic(d: int) -> float:
    """The harmonic number ``H(d) = 1 + 1/2 + ... + 1/d`` (0 for d = 0): the greedy's factor."""
    return float(sum(1.0 / k for k in range(1, d + 1)))


def greedy_bound(d: int) -> float:
    """The stated bound ``ln(d) + 1`` (>= ``H(d)``) on greedy / optimal stops, d >= 1."""
    return math.log(d) + 1.0 if d >= 1 else 1.0


@dataclass(frozen=True, eq=False)
class StopChoice:
    """The chosen stops and who picks each fruit.

    Attributes:
        stops: Indices of the chosen stops into the table's stops, increasing, shape ``(S,)``.
        assignment: Per fruit, the chosen stop index (into the table's stops)
            that picks it, -1 where no stop reaches it, shape ``(N,)``.
        objective: ``"stops"`` or ``"time"``.
        method: ``"exact"`` or ``"greedy"`` (what ran).
        optimal: Whether the choice is proven optimal for its objective.
        lower_bound: A lower bound on the optimal objective value (stops, or
            seconds of stops and cycles): the exact optimum when ``optimal``,
            else the greedy's value over its bound (stops) or the LP's.
        harvest_time: The least-time objective's value [s] of the choice:
            ``f_j`` per stop plus each fruit's service (the travel excluded).
        solve_time: Wall time of the solver [s].
    """

    stops: IntArray
    assignment: IntArray
    objective: str
    method: str
    optimal: bool
    lower_bound: float
    harvest_time: float
    solve_time: float

    def __post_init__(self) -> None:
        integers(self, "stops", (None,), np.int64)
        integers(self, "assignment", (None,), np.int64)
        if self.objective not in ("stops", "time"):
            raise InvalidArgumentError("objective", "'stops' or 'time'", repr(self.objective))
        if self.method not in ("exact", "greedy"):
            raise InvalidArgumentError("method", "'exact' or 'greedy'", repr(self.method))
        object.__setattr__(self, "optimal", bool(self.optimal))
        for name in ("lower_bound", "harvest_time", "solve_time"):
            object.__setattr__(self, name, as_float(getattr(self, name), name, nonnegative=True))

    def __repr__(self) -> str:
        return (
            f"StopChoice({self.stops.size} stops, {int((self.assignment >= 0).sum())} fruit, "
            f"{self.method}{', optimal' if self.optimal else ''}, objective {self.objective})"
        )


def _milp() -> Any:
    try:
        from scipy.optimize import milp  # the `rail` extra: imported only for the exact cover
    except ImportError:
        raise MissingDependency("scipy", "rail") from None
    return milp


def _exact_stops(cover: np.ndarray) -> IntArray:
    milp = _milp()  # first: without scipy, MissingDependency rather than an ImportError
    from scipy.optimize import Bounds, LinearConstraint
    from scipy.sparse import csr_matrix

    m = cover.shape[1]
    result = milp(
        c=np.ones(m),
        constraints=LinearConstraint(csr_matrix(cover.astype(np.float64)), lb=1.0, ub=np.inf),
        integrality=np.ones(m),
        bounds=Bounds(0.0, 1.0),
        options={"time_limit": 60.0},
    )
    if result.status != 0 or result.x is None:
        raise CukekinError(f"the set-cover program was not solved: {result.message}")
    out: IntArray = np.flatnonzero(result.x > 0.5).astype(np.int64)
    return out


def _exact_time(cost: FloatArray, fixed: FloatArray) -> IntArray:
    milp = _milp()  # first: without scipy, MissingDependency rather than an ImportError
    from scipy.optimize import Bounds, LinearConstraint
    from scipy.sparse import coo_matrix

    n, m = cost.shape
    fi, sj = np.nonzero(np.isfinite(cost))
    p = fi.size
    # Variables: x (m stops), then y (p pairs).
    c = np.concatenate([fixed, cost[fi, sj]])
    rows = np.arange(p)
    assign = coo_matrix((np.ones(p), (fi, m + rows)), shape=(n, m + p))
    link = coo_matrix(
        (
            np.concatenate([np.ones(p), -np.ones(p)]),
            (np.concatenate([rows, rows]), np.concatenate([m + rows, sj])),
        ),
        shape=(p, m + p),
    )
    constraints = [
        LinearConstraint(assign.tocsr(), lb=1.0, ub=1.0),
        LinearConstraint(link.tocsr(), lb=-np.inf, ub=0.0),
    ]
    integrality = np.concatenate([np.ones(m), np.zeros(p)])  # y integral at the optimum given x
    result = milp(
        c=c,
        constraints=constraints,
        integrality=integrality,
        bounds=Bounds(0.0, 1.0),
        options={"time_limit": 60.0},
    )
    if result.status != 0 or result.x is None:
        raise CukekinError(f"the least-time program was not solved: {result.message}")
    out: IntArray = np.flatnonzero(result.x[:m] > 0.5).astype(np.int64)
    return out


def _lists(mask: np.ndarray) -> tuple[list[list[int]], list[list[int]]]:
    """Per stop the fruit it reaches, per fruit the stops that reach it (sparse)."""
    fi, sj = np.nonzero(mask)
    by_stop: list[list[int]] = [[] for _ in range(mask.shape[1])]
    by_fruit: list[list[int]] = [[] for _ in range(mask.shape[0])]
    for i, j in zip(fi.tolist(), sj.tolist(), strict=True):
        by_stop[j].append(i)
        by_fruit[i].append(j)
    return by_stop, by_fruit


def _greedy_stops(cover: np.ndarray) -> IntArray:
    """Take the stop covering the most uncovered fruit (ties: the first) until none is left.

    The counts are kept up to date per newly covered fruit: O(pairs) in all.
    """
    by_stop, by_fruit = _lists(cover)
    count = np.array([len(f) for f in by_stop], dtype=np.int64)
    left = np.asarray(cover.any(axis=1))
    chosen: list[int] = []
    while left.any():
        j = int(count.argmax())
        chosen.append(j)
        for i in by_stop[j]:
            if left[i]:
                left[i] = False
                for k in by_fruit[i]:
                    count[k] -= 1
    return np.array(sorted(chosen), dtype=np.int64)


def _ratio(fixed: float, costs: list[float]) -> float:
    """The least (fixed + sum of the k cheapest) / k over k: a stop's cost per fruit."""
    best, total = np.inf, fixed
    for k, c in enumerate(sorted(costs), start=1):
        total += c
        best = min(best, total / k)
    return float(best)


def _greedy_time(cost: FloatArray, fixed: FloatArray) -> IntArray:
    """Take the stop of least cost per newly covered fruit until every fruit is covered.

    A stop's ratio changes only when one of its fruit is covered: only those are priced again.
    """
    finite = np.isfinite(cost)
    by_stop, by_fruit = _lists(finite)
    left = np.asarray(finite.any(axis=1))
    ratio = np.array(
        [
            _ratio(float(fixed[j]), [float(cost[i, j]) for i in f]) if f else np.inf
            for j, f in enumerate(by_stop)
        ]
    )
    chosen: list[int] = []
    while left.any():
        j = int(np.argmin(ratio))
        chosen.append(j)
        touched: set[int] = set()
        for i in by_stop[j]:
            if left[i]:
                left[i] = False
                touched.update(by_fruit[i])
        for k in touched:
            rest = [float(cost[i, k]) for i in by_stop[k] if left[i]]
            ratio[k] = _ratio(float(fixed[k]), rest) if rest else np.inf
        ratio[j] = np.inf
    return np.array(sorted(set(chosen)), dtype=np.int64)


def choose_stops(
    table: RowReach,
    *,
    objective: CoverObjective = "stops",
    method: CoverMethod = "auto",
    stop_time: float = STOP_TIME,
) -> StopChoice:
    """Choose stops that harvest every reachable fruit of ``table``.

    Args:
        table: The row's :class:`RowReach`.
        objective: ``"stops"`` (fewest stops; ties left to the solver) or
            ``"time"`` (least ``stop_time`` per stop plus cycle times).
        method: ``"exact"`` (HiGHS through ``scipy.optimize.milp``: needs the
            ``rail`` extra), ``"greedy"``, or ``"auto"``: exact when scipy is
            installed and the table has at most 200,000 reachable pairs.
        stop_time: The cost [s] >= 0 of one stop (``objective="time"``).

    Returns:
        A :class:`StopChoice`; fruit no stop reaches have assignment -1 (see
        :meth:`RowReach.unreachable` for why).

    Raises:
        InvalidArgumentError: a bad objective, method or stop time.
        MissingDependency: ``method="exact"`` without scipy.
        CukekinError: no fruit of the row is reachable from any stop.
    """
    if not isinstance(table, RowReach):
        raise InvalidArgumentError("table", "a RowReach (cukekin.row_reach)", type(table).__name__)
    if objective not in ("stops", "time"):
        raise InvalidArgumentError("objective", "one of ['stops', 'time']", repr(objective))
    if method not in ("auto", "exact", "greedy"):
        raise InvalidArgumentError("method", "one of ['auto', 'exact', 'greedy']", repr(method))
    cost_stop = as_float(stop_time, "stop_time", nonnegative=True, maximum=1e6, unit="s")
    reach = table.reachable
    covered = reach.any(axis=1)
    if not covered.any():
        raise CukekinError(
            f"no fruit of the row is reachable from any of the {table.stops.size} stops: "
            + "; ".join(f"fruit {i}: {why}" for i, why in list(table.unreachable().items())[:5])
        )
    cover = reach[covered]
    n, m = reach.shape
    service = np.full((n, m), np.inf)
    service[table.pairs[:, 0], table.pairs[:, 1]] = table.service_time
    trip = np.full((n, m), np.inf)  # home to the line and back
    trip[table.pairs[:, 0], table.pairs[:, 1]] = 2.0 * table.transit_time
    # A stop pays its stop time and at least one trip from home and back (the tour's ends);
    # each fruit its own service. Moves between a stop's lines are left out: a lower bound
    # of the stop's tour, whose order plan_row then finds.
    nearest = trip.min(axis=0)
    fixed = cost_stop + np.where(np.isfinite(nearest), nearest, 0.0)
    cost = service[covered]
    if method == "auto":
        try:
            _milp()
            method = "exact" if int(cover.sum()) <= EXACT_LIMIT else "greedy"
        except MissingDependency:
            method = "greedy"
    start = time.perf_counter()
    if objective == "stops":
        chosen = _exact_stops(cover) if method == "exact" else _greedy_stops(cover)
    else:
        chosen = _exact_time(cost, fixed) if method == "exact" else _greedy_time(cost, fixed)
    elapsed = time.perf_counter() - start
    missed = np.flatnonzero(covered & ~reach[:, chosen].any(axis=1))
    if missed.size:  # a solver's answer checked, never a plan that silently skips fruit
        raise CukekinError(
            f"the {method} choice of stops leaves {missed.size} reachable fruit uncovered "
            f"(fruit {missed[:10].tolist()}): the solver failed"
        )
    sub = np.where(reach[:, chosen], service[:, chosen], np.inf)
    assignment = np.where(covered, chosen[np.argmin(sub, axis=1)], -1).astype(np.int64)
    used = np.unique(assignment[assignment >= 0])  # a chosen stop that picks nothing is dropped
    harvest = float(fixed[used].sum() + service[covered, assignment[covered]].sum())
    if method == "exact":
        bound = float(used.size) if objective == "stops" else harvest
    elif objective == "stops":
        d = int(cover.sum(axis=0).max())
        bound = float(math.ceil(used.size / harmonic(d) - 1e-9))
    else:
        bound = float(cost.min(axis=1).sum() + fixed.min())  # each fruit at its cheapest, one stop
    return StopChoice(
        stops=frozen(used.astype(np.int64)),
        assignment=frozen(assignment),
        objective=objective,
        method=method,
        optimal=method == "exact",
        lower_bound=bound,
        harvest_time=harvest,
        solve_time=elapsed,
    )
