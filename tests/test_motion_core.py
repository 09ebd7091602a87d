"""cukekin._motion_core: the compiled via-point planner and retarget kernel, called directly."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cukekin import _motion_core as core

KNOTS = np.array([[0.0, 0.8, -1.2, 0.4], [0.2, 0.7, -0.9, 0.2], [0.8, 0.45, -0.5, 0.05]])
ONES = np.ones(4)


def _plan(**kwargs: object) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    args: dict[str, object] = {
        "knots": KNOTS,
        "vmax": 0.5 * ONES,
        "amax": ONES,
        "jmax": None,
        "period": 0.01,
        "grid_points": 300,
        "max_samples": 1e7,
    }
    args.update(kwargs)
    return core.via_plan(**args)  # type: ignore[arg-type]


def test_a_plan_on_the_clock_through_the_knots() -> None:
    status, q, dq, ddq, marks = _plan()
    assert status == core.PLAN_OK
    assert q.shape == dq.shape == ddq.shape and q.shape[1] == 4
    np.testing.assert_array_equal(q[[0, -1]], KNOTS[[0, -1]])
    np.testing.assert_array_equal(dq[[0, -1]], 0.0)
    assert marks.shape == (3,) and marks[0] == 0.0
    assert marks[-1] == pytest.approx((q.shape[0] - 1) * 0.01)
    assert (np.abs(dq) <= 0.5 * (1 + 1e-9)).all() and (np.abs(ddq) <= 1 + 1e-9).all()


def test_the_statuses() -> None:
    assert _plan(max_samples=10.0)[0] == core.PLAN_TOO_LONG
    unbounded = np.full(4, math.inf)
    assert _plan(vmax=unbounded, amax=unbounded)[0] == core.PLAN_INFEASIBLE
    assert (
        _plan(knots=np.array([[0.0], [1e308], [-1e308]]), vmax=ONES[:1], amax=ONES[:1])[0]
        == core.PLAN_OVERFLOW
    )


def test_shapes_are_checked() -> None:
    with pytest.raises(ValueError, match="limits of shape"):
        _plan(vmax=ONES[:3])
    with pytest.raises(ValueError, match="every argument"):
        core.stop_profiles(ONES, ONES, ONES, ONES[:2], ONES, ONES, ONES, 0.01, 1e7)


def test_stop_profiles_start_at_the_state_and_rest_on_the_goal() -> None:
    q0, v0, a0 = np.zeros(2), np.array([0.5, -0.2]), np.array([0.3, 0.0])
    goal = np.array([1.0, -0.5])
    status, q, dq, ddq = core.stop_profiles(
        q0, v0, a0, goal, ONES[:2], 2 * ONES[:2], 10 * ONES[:2], 0.01, 1e7
    )
    assert status == core.PLAN_OK
    np.testing.assert_array_equal(q[0], q0)
    np.testing.assert_array_equal(dq[0], v0)
    np.testing.assert_array_equal(ddq[0], a0)
    np.testing.assert_array_equal(q[-1], goal)
    assert (np.abs(np.diff(ddq, axis=0)) <= 10 * 0.01 * (1 + 1e-9)).all()
    too_long = core.stop_profiles(q0, v0, a0, goal, ONES[:2], ONES[:2], ONES[:2], 0.01, 5.0)
    assert too_long[0] == core.PLAN_TOO_LONG
