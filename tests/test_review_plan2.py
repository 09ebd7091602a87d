"""Review of plan_path's failure report and refinement (task rev-plan2): regressions."""

from __future__ import annotations

import importlib
import time
from typing import Any

import numpy as np
import pytest

import cukekin as ck
from cukekin.collision import _planner

HOME = np.array([-1.5, 1.5, -1.5, 1.5])
ROW_COST = 0.1  # [s] one configuration's clearance, slowed down as on meshes (10-15 ms)


def _slow_clearance(
    monkeypatch: pytest.MonkeyPatch, checker: ck.CollisionChecker
) -> list[tuple[int, float]]:
    """Slow ``checker._clearance`` to ROW_COST a row; each call's rows and end time."""
    calls: list[tuple[int, float]] = []
    clearance = checker._clearance

    def slow(q: np.ndarray) -> Any:
        time.sleep(ROW_COST * len(q))
        out = clearance(q)
        calls.append((len(q), time.perf_counter()))
        return out

    monkeypatch.setattr(checker, "_clearance", slow)
    return calls


@pytest.fixture(scope="module")
def blocked() -> tuple[ck.CollisionChecker, np.ndarray]:
    """The cucumber arm from home to before a fruit whose straight line collides.

    A ball sits at the tool of each via the planner tries before its trees (the ends'
    middle with the first joint moved by 1/6 and 2/6 of its range, up and down), so that
    only the trees, with their steps of 1e-7 rad, remain.
    """
    arm = ck.CucumberArm()
    row = ck.plant_row(seed=5)
    checker = ck.CollisionChecker(arm, row.scene)
    for center in row.fruit_centers:
        goal = np.asarray(arm.ik(center - (0.1, 0.0, 0.0)).q)
        ok = np.isfinite(goal).all() and checker.free(goal)
        if ok and not checker.check_segment(HOME, goal).ok:
            scene = ck.plant_row(seed=5).scene
            span = arm.upper[0] - arm.lower[0]
            for reach in (1 / 6, -1 / 6, 2 / 6, -2 / 6):
                via = 0.5 * (HOME + goal)
                via[0] = np.clip(via[0] + reach * span, arm.lower[0], arm.upper[0])
                scene.add_sphere(np.asarray(arm.fk(via))[:3, 3], 0.03)
            checker = ck.CollisionChecker(arm, scene)
            assert checker.free(np.stack([HOME, goal])).all()
            return checker, goal
    raise AssertionError("no fruit whose straight approach collides")


@pytest.mark.parametrize("timeout", [0.05, 0.3])
def test_the_failure_report_ends_within_one_clearance_of_the_deadline(
    monkeypatch: pytest.MonkeyPatch, blocked: tuple[ck.CollisionChecker, np.ndarray], timeout: float
) -> None:
    # On the UR5's meshes a clearance costs 10-15 ms: the report's clearances of the ends
    # (two rows, begun just before the deadline) and its batches of 8 (begun before it)
    # ran 20-80 ms past timeouts of 0.01-0.3 s (a timeout of 1 ms returned after 20-30 ms).
    checker, goal = blocked
    calls = _slow_clearance(monkeypatch, checker)
    started = time.perf_counter()
    with pytest.raises(ck.PlanningFailed, match="neither q_start nor q_goal"):
        ck.plan_path(checker, HOME, goal, timeout=timeout, step=1e-7, seed=0)
    deadline = started + timeout
    late = sum(rows for rows, ended in calls if ended > deadline)
    assert late <= 1, calls  # the blocking pair's newest configuration at most
    assert time.perf_counter() - started < timeout + 2 * ROW_COST


def test_the_blocking_pair_batches_stop_before_the_deadline(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    checker = ck.CollisionChecker(ck.CucumberArm(), ck.plant_row(plants=1).scene)
    calls = _slow_clearance(monkeypatch, checker)
    refused = np.tile([0.0, 0.3, -0.6, 0.3], (64, 1))
    deadline = time.perf_counter() + 5.5 * ROW_COST
    pair, _, per_row = _planner._blocking_pair(checker, refused, deadline)
    assert pair is not None and per_row >= ROW_COST
    assert calls[0][0] == 1  # the newest alone, measured
    assert all(ended <= deadline for _, ended in calls)  # no batch runs past it
    assert sum(rows for rows, _ in calls) >= 3  # and batches fill the time there is


def test_the_ends_clearances_are_measured_one_at_a_time_when_nothing_was(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    checker = ck.CollisionChecker(ck.CucumberArm(), ck.plant_row(plants=1).scene)
    calls = _slow_clearance(monkeypatch, checker)
    ends = np.stack([HOME, HOME])
    words = _planner._end_clearances(checker, ends, time.perf_counter() + 1.5 * ROW_COST, 0.0)
    assert [rows for rows, _ in calls] == [1] and words.startswith(" (clearance of q_start")
    calls.clear()
    words = _planner._end_clearances(checker, ends, time.perf_counter() + 5 * ROW_COST, 0.0)
    assert [rows for rows, _ in calls] == [1, 1] and words.startswith(" (clearances ")
    calls.clear()
    assert _planner._end_clearances(checker, ends, time.perf_counter() + 1.0, 0.6) == ""
    assert _planner._end_clearances(checker, ends, time.perf_counter() + 5.0, 0.1) != ""
    assert [rows for rows, _ in calls] == [2]


def test_the_benchmarks_statistics_line_counts_only_solved_plans(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # A path returned past the 1 s timeout is unsolved in the row, yet its checks and
    # iterations went into the line that says they are the solved plans' counts.
    import os

    for name in ("CUKEKIN_NUM_THREADS", "OMP_NUM_THREADS"):  # set by the module's import
        monkeypatch.setenv(name, os.environ.get(name, "1"))
    # Imported by name: mypy would check the benchmark's optional tools' imports too.
    baselines: Any = importlib.import_module("benchmarks.baselines")

    checker = ck.CollisionChecker(ck.CucumberArm(), ck.Scene())
    path = ck.plan_path(checker, HOME, np.zeros(4))
    late = ck.plan_path(checker, HOME, np.zeros(4)).view(ck.PlannedPath)
    late.checks, late.iterations = 10**6, 10**6
    outcomes = [
        baselines.Outcome(True, 0.01, 0.01, None, path),
        baselines.Outcome(False, 2.0, 2.0, None, late),  # past the timeout
    ]
    line = baselines.plan_statistics(baselines.Row("set", "cukekin", outcomes, None, 0, 0))
    assert f"total {path.checks};" in line and f"total {path.iterations}" in line
    only_late = baselines.Row("set", "cukekin", outcomes[1:], None, 0, 0)
    assert baselines.plan_statistics(only_late).endswith("no path")


def test_a_planned_path_cannot_be_made_writeable(
    blocked: tuple[ck.CollisionChecker, np.ndarray],
) -> None:
    # The path was a view of the core's array, whose owner is a writable buffer: numpy let
    # `path.flags.writeable = True` through, and the documented read-only path was edited.
    checker, goal = blocked
    straight = ck.plan_path(ck.CollisionChecker(ck.CucumberArm(), ck.Scene()), HOME, goal)
    tree = ck.plan_path(checker, HOME, goal, timeout=30.0, seed=0)
    for path in (straight, tree):
        views = [path, path[1:], path[:, ::2], path.view(np.ndarray)]
        base = path.base
        while isinstance(base, np.ndarray) and not base.flags.owndata:  # views, not the owner
            views.append(base)
            base = base.base
        for view in views:
            with pytest.raises(ValueError, match="WRITEABLE"):
                view.flags.writeable = True
        np.testing.assert_array_equal(path[[0, -1]], np.stack([HOME, goal]))
