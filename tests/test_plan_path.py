"""plan_path: collision-free, deterministic, and its failures."""

from __future__ import annotations

import itertools
import pickle
import time
from typing import Any

import numpy as np
import pytest

import cukekin as ck
from tests.robots import UR5_URDF, robot_arm, robot_file

HOME = np.array([-1.5, 1.5, -1.5, 1.5])  # parked: turned along the row, wrist up
DENSE = 0.002  # [rad]


def _dense_free(checker: ck.CollisionChecker, path: np.ndarray) -> bool:
    for a, b in itertools.pairwise(path):
        steps = max(2, int(np.ceil(np.abs(b - a).max() / DENSE)) + 1)
        s = np.linspace(0.0, 1.0, steps)[:, None]
        if not checker.free(a + s * (b - a)).all():
            return False
    return True


@pytest.fixture(scope="module")
def problem() -> tuple[ck.CollisionChecker, np.ndarray]:
    """Home to 10 cm in front of a fruit behind another plant's fruit: the line collides."""
    arm = ck.CucumberArm()
    row = ck.plant_row(seed=5)  # its fruit at y = 0.4 m lies behind another plant's
    checker = ck.CollisionChecker(arm, row.scene)
    for center in row.fruit_centers:
        goal = arm.ik(center - (0.1, 0.0, 0.0)).q
        if (
            np.isfinite(goal).all()
            and checker.free(goal)
            and not checker.check_segment(HOME, goal).ok
        ):
            return checker, np.asarray(goal)
    raise AssertionError("no fruit whose straight approach collides")


def test_the_path_is_free_and_joins_the_ends(
    problem: tuple[ck.CollisionChecker, np.ndarray],
) -> None:
    checker, goal = problem
    path = ck.plan_path(checker, HOME, goal, timeout=5.0, seed=1)
    assert path.ndim == 2 and path.shape[1] == 4 and path.shape[0] >= 3
    np.testing.assert_array_equal(path[0], HOME)
    np.testing.assert_array_equal(path[-1], goal)
    assert checker.check_path(path).ok
    assert _dense_free(checker, path)
    assert checker.arm.within_limits(path).all()
    assert not path.flags.writeable


def test_deterministic_for_a_seed(problem: tuple[ck.CollisionChecker, np.ndarray]) -> None:
    checker, goal = problem
    a = ck.plan_path(checker, HOME, goal, timeout=5.0, seed=3)
    b = ck.plan_path(checker, HOME, goal, timeout=5.0, seed=3)
    np.testing.assert_array_equal(a, b)


def test_a_free_line_is_returned_as_is() -> None:
    checker = ck.CollisionChecker(ck.CucumberArm(), ck.Scene())
    goal = np.array([0.5, 0.6, -0.8, 0.2])
    np.testing.assert_array_equal(ck.plan_path(checker, HOME, goal), np.stack([HOME, goal]))


def test_colliding_ends_name_the_pair() -> None:
    arm = ck.CucumberArm()
    scene = ck.Scene()
    scene.add_sphere(arm.fk(HOME)[:3, 3], 0.03, name="fruit")
    checker = ck.CollisionChecker(arm, scene)
    goal = np.array([0.5, 0.6, -0.8, 0.2])
    with pytest.raises(ck.PlanningFailed) as info:
        ck.plan_path(checker, HOME, goal)
    assert info.value.argument == "q_start" and info.value.pair is not None
    assert info.value.pair[1] == "fruit" and "q_start" in str(info.value)
    with pytest.raises(ck.PlanningFailed) as info:
        ck.plan_path(checker, goal, HOME)
    assert info.value.argument == "q_goal"
    assert isinstance(info.value, ck.CukekinError)


def test_no_path_within_the_timeout(problem: tuple[ck.CollisionChecker, np.ndarray]) -> None:
    checker, goal = problem  # the straight line collides: the trees must grow, and cannot
    with pytest.raises(ck.PlanningFailed, match="timeout") as info:
        ck.plan_path(checker, HOME, goal, timeout=1e-6)
    assert info.value.pair is None and info.value.argument is None


def test_bad_input() -> None:
    checker = ck.CollisionChecker(ck.CucumberArm(), ck.Scene())
    with pytest.raises(ck.InvalidArgumentError, match="checker"):
        ck.plan_path("checker", HOME, HOME)  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="timeout"):
        ck.plan_path(checker, HOME, HOME, timeout=0.0)
    with pytest.raises(ck.InvalidArgumentError, match="seed"):
        ck.plan_path(checker, HOME, HOME, seed=-1)
    with pytest.raises(ck.JointLimitError, match="q_goal"):
        ck.plan_path(checker, HOME, HOME + 10.0)


def test_the_ur5_with_its_meshes_goes_around_a_fruit() -> None:
    # On meshes the planner proves its steps by checks with a slack (clearances of meshes
    # made it time out): the base turns past a fruit that the straight line hits.
    arm = robot_arm("ur5")
    urdf = robot_file(UR5_URDF)
    start = np.array([0.0, -1.2, 1.2, -1.57, -1.57, 0.0])
    goal, middle = start.copy(), start.copy()
    goal[0], middle[0] = 1.6, 0.8
    scene = ck.Scene()
    scene.add_sphere(arm.fk(middle)[:3, 3], 0.08, name="fruit")
    checker = ck.CollisionChecker(
        arm, scene, package_dirs=[urdf.parents[4]], srdf=urdf.parents[1] / "srdf" / "ur5.srdf"
    )
    assert not _dense_free(checker, np.stack([start, goal]))
    path = ck.plan_path(checker, start, goal, timeout=5.0, seed=0)
    np.testing.assert_array_equal(path[[0, -1]], np.stack([start, goal]))
    assert _dense_free(checker, path) and checker.check_path(path).ok


# The review of 18 Dec: a tiny step and a huge shortcut budget ran for minutes.
_BLOCKED = (
    np.array([1.14096023, 0.8505253, -1.10000999, -0.24288526]),
    np.array([-1.48182746, 0.19522371, -0.51738196, 0.46240949]),
)


@pytest.mark.parametrize("options", [{"step": 1e-8}, {"step": 0.05, "shortcuts": 200_000}])
def test_the_timeout_bounds_every_phase(options: dict[str, float]) -> None:
    checker = ck.CollisionChecker(ck.CucumberArm(), ck.plant_row().scene)
    started = time.perf_counter()
    try:
        path = ck.plan_path(checker, *_BLOCKED, timeout=0.5, **options)  # type: ignore[arg-type]
    except ck.PlanningFailed:
        pass
    else:
        assert _dense_free(checker, path)
    assert time.perf_counter() - started < 10.0  # 0.5 s and one last step (was 269 s)


def test_the_greedy_pass_stops_at_the_deadline(
    problem: tuple[ck.CollisionChecker, np.ndarray], monkeypatch: pytest.MonkeyPatch
) -> None:
    # The greedy pass of shortcut() tried every later waypoint from each one without
    # looking at the clock: on the UR5 with a gripper, timeout=4 returned after 9-21 s.
    # Here each of its segment checks is made slow once the first path is found. The
    # Python planner (kept for the benchmarks; the compiled one's deadline is tested in
    # tests/test_plan_core.py).
    from cukekin.collision import _planner_py as _planner

    checker, goal = problem
    segment_free = _planner._Planner.segment_free
    shortcut = _planner._Planner.shortcut

    def slow(self: Any, a: np.ndarray, b: np.ndarray) -> bool:
        if getattr(self, "found", False):
            time.sleep(0.02)
        return segment_free(self, a, b)

    def marked(self: Any, path: list[np.ndarray], rng: Any, attempts: int) -> Any:
        self.found = True
        return shortcut(self, path, rng, attempts)

    monkeypatch.setattr(_planner._Planner, "segment_free", slow)
    monkeypatch.setattr(_planner._Planner, "shortcut", marked)
    timeout = 3.0
    started = time.perf_counter()
    path = _planner.plan_path_python(
        checker, HOME, goal, timeout=timeout, seed=1, step=0.01, shortcuts=0
    )
    elapsed = time.perf_counter() - started
    assert elapsed < timeout + 0.3, elapsed  # one slow check past the deadline at most
    assert isinstance(path, ck.PlannedPath) and _dense_free(checker, path)
    assert 0.0 < path.time_to_first_solution <= path.planning_time <= elapsed
    assert path.iterations >= 1


def test_the_result_says_how_long_the_first_path_took(
    problem: tuple[ck.CollisionChecker, np.ndarray],
) -> None:
    checker, goal = problem
    path = ck.plan_path(checker, HOME, goal, timeout=5.0, seed=1)
    assert isinstance(path, np.ndarray) and isinstance(path, ck.PlannedPath)
    assert 0.0 < path.time_to_first_solution <= path.planning_time < 5.0
    assert path.iterations >= 1 and not path.flags.writeable
    copy = pickle.loads(pickle.dumps(path))
    assert isinstance(copy, ck.PlannedPath) and not copy.flags.writeable
    np.testing.assert_array_equal(copy, path)
    assert (copy.time_to_first_solution, copy.iterations) == (
        path.time_to_first_solution,
        path.iterations,
    )
    view = path[1:]
    assert isinstance(view, ck.PlannedPath)  # views keep the attributes
    assert view.time_to_first_solution == path.time_to_first_solution
    straight = ck.plan_path(ck.CollisionChecker(ck.CucumberArm(), ck.Scene()), HOME, goal)
    assert straight.iterations == 0 and straight.time_to_first_solution <= straight.planning_time


def _without_vias(
    checker: ck.CollisionChecker, goal: np.ndarray
) -> tuple[ck.CollisionChecker, np.ndarray]:
    """The problem with a ball at the tool of each via the planner tries before its trees.

    The vias: the ends' middle with the first joint moved by 1/6 and 2/6 of its range,
    up and down (src/core/plan/rrt_connect.cpp); with them blocked, only the trees remain.
    """
    arm = checker.arm
    scene = ck.plant_row(seed=5).scene
    middle = 0.5 * (HOME + goal)
    span = arm.upper[0] - arm.lower[0]
    for reach in (1 / 6, -1 / 6, 2 / 6, -2 / 6):
        via = middle.copy()
        via[0] = np.clip(via[0] + reach * span, arm.lower[0], arm.upper[0])
        scene.add_sphere(np.asarray(arm.fk(via))[:3, 3], 0.03)
    blocked = ck.CollisionChecker(arm, scene)
    assert blocked.free(np.stack([HOME, goal])).all()
    return blocked, goal


def test_a_timeout_names_the_pair_that_blocks_and_that_the_ends_are_free(
    problem: tuple[ck.CollisionChecker, np.ndarray],
) -> None:
    checker, goal = _without_vias(*problem)
    # Steps of 1e-7 rad cannot cross the 2 rad between the ends in 0.3 s (1 mm steps did
    # while the planner was Python); the straight line's collision is refused first, and
    # the vias tried before the trees collide.
    with pytest.raises(ck.PlanningFailed, match="neither q_start nor q_goal") as info:
        ck.plan_path(checker, HOME, goal, timeout=0.3, step=1e-7, seed=0)
    assert info.value.argument is None
    assert info.value.pair is not None  # the pair nearest where steps were refused
    names = {shape.name for shape in checker.shapes} | set(checker.scene.names)
    assert info.value.pair[0] in names and info.value.pair[1] in names
    assert repr(info.value.pair[0]) in str(info.value)
