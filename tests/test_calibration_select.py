"""The identifiable subset: redundant and dead columns fixed, the condition number right."""

from __future__ import annotations

import numpy as np
import pytest

from cukekin.calibration._select import condition_number, select, singular_values


def test_redundant_and_dead_columns_are_fixed() -> None:
    rng = np.random.default_rng(0)
    base = rng.normal(size=(60, 4))
    matrix = np.column_stack([base, 3.0 * base[:, 1] - base[:, 2], np.zeros(60), base[:, 0] * 1e3])
    chosen = select(matrix, [0, 1, 2, 3, 4, 5, 6], max_condition=1e4)
    assert chosen.kept == (0, 1, 2, 3) and chosen.fixed == (4, 5, 6)
    assert chosen.rank == 4
    scaled = matrix[:, :4] / np.linalg.norm(matrix[:, :4], axis=0)
    assert chosen.condition == pytest.approx(np.linalg.cond(scaled), rel=1e-9)
    # the order decides which of two redundant columns is kept
    assert select(matrix, [4, 0, 1, 2, 3], max_condition=1e4).fixed == (2,)


def test_near_redundancy_is_judged_by_the_limit() -> None:
    rng = np.random.default_rng(1)
    a = rng.normal(size=(50, 2))
    near = np.column_stack([a, a[:, 0] + 1e-3 * rng.normal(size=50)])
    assert select(near, [0, 1, 2], max_condition=1e2).fixed == (2,)
    assert select(near, [0, 1, 2], max_condition=1e5).kept == (0, 1, 2)


def test_condition_and_singular_values() -> None:
    rng = np.random.default_rng(2)
    tall = rng.normal(size=(300, 5)) * [1.0, 10.0, 100.0, 1e3, 1e4]
    np.testing.assert_allclose(
        singular_values(tall), np.linalg.svd(tall, compute_uv=False), rtol=1e-12
    )
    assert condition_number(np.zeros((5, 0))) == 1.0
    assert condition_number(np.column_stack([tall[:, 0], np.zeros(300)])) == np.inf
    assert condition_number(tall) == pytest.approx(
        np.linalg.cond(tall / np.linalg.norm(tall, axis=0)), rel=1e-9
    )
