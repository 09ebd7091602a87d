"""cukekin.choose_stops: the exact set cover against brute force, the greedy's bound, least time."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin.rail import greedy_bound, harmonic

pytest.importorskip("scipy")


def _table(reach: np.ndarray, cost: np.ndarray | None = None) -> ck.RowReach:
    """A RowReach of a given reach matrix (the solvers read only status and cycle times)."""
    n, m = reach.shape
    status = np.where(reach, ck.Reach.OK, ck.Reach.OUT_OF_REACH).astype(np.int8)
    cycle = np.where(reach, 10.0 if cost is None else cost, np.inf)
    pairs = np.argwhere(reach).astype(np.int64)
    p = pairs.shape[0]
    return ck.RowReach(
        fruit=np.zeros((n, 3)),
        stops=np.arange(m, dtype=np.float64),
        status=status,
        cycle_time=cycle,
        pairs=pairs,
        q_grasp=np.zeros((p, 4)),
        q_pre=np.zeros((p, 4)),
        service_time=cycle[reach],
        transit_time=np.zeros(p),
        pitch=np.zeros(p),
        names=("",) * n,
        beyond_rail=np.zeros(n, bool),
        home=np.zeros(4),
    )


def _brute_stops(reach: np.ndarray) -> int:
    need = reach.any(axis=1)
    for k in range(1, reach.shape[1] + 1):
        for subset in itertools.combinations(range(reach.shape[1]), k):
            if reach[need][:, list(subset)].any(axis=1).all():
                return k
    return 0


def _brute_time(cost: np.ndarray, stop_time: float) -> float:
    need = np.isfinite(cost).any(axis=1)
    best = math.inf
    m = cost.shape[1]
    for k in range(1, m + 1):
        for subset in itertools.combinations(range(m), k):
            c = cost[need][:, list(subset)].min(axis=1)
            if np.isfinite(c).all():
                best = min(best, stop_time * k + float(c.sum()))
    return best


reach_matrices = (
    st.integers(0, 2**31 - 1)
    .map(lambda seed: np.random.default_rng(seed).random((9, 7)) < 0.3)
    .filter(lambda r: r.any())
)


@settings(max_examples=40, deadline=None)
@given(reach_matrices)
def test_exact_stops_is_the_brute_force_optimum(reach: np.ndarray) -> None:
    choice = ck.choose_stops(_table(reach), objective="stops", method="exact")
    assert choice.optimal and choice.method == "exact"
    assert choice.stops.size == _brute_stops(reach)
    covered = reach.any(axis=1)
    np.testing.assert_array_equal(choice.assignment >= 0, covered)
    assert reach[
        covered, choice.assignment[covered]
    ].all()  # each fruit picked by a stop that reaches it


@settings(max_examples=40, deadline=None)
@given(reach_matrices)
def test_greedy_keeps_its_bound(reach: np.ndarray) -> None:
    greedy = ck.choose_stops(_table(reach), objective="stops", method="greedy")
    best = _brute_stops(reach)
    d = int(reach.sum(axis=0).max())
    assert best <= greedy.stops.size <= harmonic(d) * best + 1e-9
    assert harmonic(d) <= greedy_bound(d) + 1e-12
    assert greedy.lower_bound <= best  # what it reports as a lower bound is one


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(0.0, 20.0))
def test_exact_least_time_is_the_brute_force_optimum(seed: int, stop_time: float) -> None:
    rng = np.random.default_rng(seed)
    reach = rng.random((8, 6)) < 0.4
    if not reach.any():
        reach[0, 0] = True
    cost = np.where(reach, rng.uniform(2.0, 12.0, reach.shape), np.inf)
    choice = ck.choose_stops(
        _table(reach, cost), objective="time", method="exact", stop_time=stop_time
    )
    assert choice.harvest_time == pytest.approx(_brute_time(cost, stop_time), rel=1e-9, abs=1e-9)


def test_fewest_stops_and_least_time_differ_where_a_stop_saves_time() -> None:
    # One stop reaches both fruit slowly; two stops reach one each quickly.
    reach = np.array([[True, True, False], [True, False, True]])
    cost = np.array([[30.0, 5.0, np.inf], [30.0, np.inf, 5.0]])
    table = _table(reach, cost)
    fewest = ck.choose_stops(table, objective="stops", method="exact")
    fastest = ck.choose_stops(table, objective="time", method="exact", stop_time=3.0)
    assert fewest.stops.tolist() == [0]
    assert fastest.stops.tolist() == [1, 2] and fastest.harvest_time == pytest.approx(16.0)
    greedy = ck.choose_stops(table, objective="time", method="greedy", stop_time=3.0)
    assert greedy.harvest_time >= fastest.harvest_time


def test_unreachable_fruit_keep_minus_one_and_nothing_reachable_raises() -> None:
    reach = np.array([[True, False], [False, False]])
    choice = ck.choose_stops(_table(reach), method="greedy")
    assert choice.assignment.tolist() == [0, -1]
    with pytest.raises(ck.CukekinError, match="no fruit of the row is reachable"):
        ck.choose_stops(_table(np.zeros((2, 2), bool)))


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"objective": "money"}, "objective"),
        ({"method": "lp"}, "method"),
        ({"stop_time": -1.0}, "stop_time"),
    ],
)
def test_bad_options(kwargs: dict[str, object], argument: str) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.choose_stops(_table(np.ones((1, 1), bool)), **kwargs)  # type: ignore[arg-type]
    assert info.value.argument == argument


def test_without_scipy_auto_is_greedy_and_exact_says_what_to_install(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from cukekin.rail import _cover

    def missing() -> None:
        raise ck.MissingDependency("scipy", "rail")

    monkeypatch.setattr(_cover, "_milp", missing)
    table = _table(np.array([[True, False], [False, True]]))
    assert ck.choose_stops(table).method == "greedy"
    with pytest.raises(ck.MissingDependency, match=r"cukekin\[rail\]"):
        ck.choose_stops(table, method="exact")


@pytest.mark.parametrize("objective", ["stops", "time"])
def test_exact_without_scipy_importable_raises_missing_dependency(
    monkeypatch: pytest.MonkeyPatch, objective: str
) -> None:
    # Not _milp patched: scipy itself unimportable, as in an install without the rail extra.
    import sys

    for name in ("scipy", "scipy.optimize", "scipy.sparse"):
        monkeypatch.setitem(sys.modules, name, None)
    table = _table(np.array([[True, False], [False, True]]))
    assert ck.choose_stops(table, objective=objective).method == "greedy"  # type: ignore[arg-type]
    with pytest.raises(ck.MissingDependency, match=r"cukekin\[rail\]"):
        ck.choose_stops(table, objective=objective, method="exact")  # type: ignore[arg-type]


@pytest.mark.parametrize("chosen", [[], [0]])
def test_a_cover_that_misses_a_reachable_fruit_is_an_error(
    monkeypatch: pytest.MonkeyPatch, chosen: list[int]
) -> None:
    from cukekin.rail import _cover

    monkeypatch.setattr(_cover, "_greedy_stops", lambda cover: np.array(chosen, dtype=np.int64))
    table = _table(np.array([[True, False], [False, True]]))
    with pytest.raises(ck.CukekinError, match="uncovered") as info:
        ck.choose_stops(table, objective="stops", method="greedy")
    assert not isinstance(info.value, ck.InvalidArgumentError)
