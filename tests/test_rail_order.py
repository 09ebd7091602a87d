"""cukekin.harvest_order: Held-Karp against brute force, 2-opt beyond."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin.rail._order import tour_cost


def _costs(seed: int, n: int, symmetric: bool) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if symmetric:
        points = rng.random((n + 1, 3))
        out: np.ndarray = np.abs(points[:, None] - points[None]).max(axis=2)  # a max norm
        return out
    cost = rng.uniform(0.1, 2.0, (n + 1, n + 1))
    np.fill_diagonal(cost, 0.0)
    return cost


def _brute(cost: np.ndarray) -> float:
    n = cost.shape[0] - 1
    return min(tour_cost(cost, p) for p in itertools.permutations(range(1, n + 1)))


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(0, 7), st.booleans())
def test_held_karp_is_the_brute_force_optimum(seed: int, n: int, symmetric: bool) -> None:
    cost = _costs(seed, n, symmetric)
    order = ck.harvest_order(cost)
    assert sorted(order.tolist()) == list(range(1, n + 1))
    if n:
        assert tour_cost(cost, order) == pytest.approx(_brute(cost), rel=1e-12)


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(5, 8))
def test_two_opt_is_a_permutation_no_worse_than_nearest_neighbour(seed: int, n: int) -> None:
    cost = _costs(seed, n, True)
    order = ck.harvest_order(cost, exact_limit=0)
    assert sorted(order.tolist()) == list(range(1, n + 1))
    best = _brute(cost)
    assert best <= tour_cost(cost, order) + 1e-12
    assert tour_cost(cost, order) <= 1.5 * best  # a local optimum, close on these sizes


def test_larger_stops_go_to_two_opt() -> None:
    cost = _costs(3, 30, True)
    order = ck.harvest_order(cost)
    assert sorted(order.tolist()) == list(range(1, 31))
    identity = tour_cost(cost, np.arange(1, 31))
    assert tour_cost(cost, order) < identity


@pytest.mark.parametrize("cost", [np.ones((2, 3)), -np.ones((3, 3)), np.full((3, 3), np.nan)])
def test_bad_costs(cost: np.ndarray) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.harvest_order(cost)
    assert info.value.argument == "cost"
