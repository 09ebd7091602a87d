"""The compiled planner behind plan_path: seeds, deadlines, Ctrl-C, exact paths, any arm."""

from __future__ import annotations

import itertools
import math
import re
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from tests.robots import PANDA_URDF, robot_arm, robot_file
from tests.sigint import interrupt_script

DENSE = 0.002  # [rad] the dense exact check of every returned path
HOME = np.array([-1.5, 1.5, -1.5, 1.5])
ROOT = Path(__file__).resolve().parents[1]


def dense_free(checker: ck.CollisionChecker, path: np.ndarray) -> bool:
    """Every configuration every 0.002 rad along the polyline is free (the checker's ``free``)."""
    for a, b in itertools.pairwise(path):
        steps = max(2, math.ceil(float(np.abs(b - a).max()) / DENSE) + 1)
        s = np.linspace(0.0, 1.0, steps)[:, None]
        if not checker.free(a + s * (b - a)).all():
            return False
    return True


def _panda_scene() -> ck.Scene:
    """A table under the Panda and a shelf of boards in front of it, a fruit on a board."""
    scene = ck.Scene()
    scene.add_box((0.45, 0.0, -0.03), (1.3, 1.6, 0.04), name="table")
    scene.add_box((0.77, -0.4, 0.45), (0.3, 0.02, 0.9), name="shelf_left")
    scene.add_box((0.77, 0.4, 0.45), (0.3, 0.02, 0.9), name="shelf_right")
    scene.add_box((0.92, 0.0, 0.45), (0.02, 0.8, 0.9), name="shelf_back")
    for k, z in enumerate((0.1, 0.4, 0.65)):
        scene.add_box((0.77, 0.0, z), (0.3, 0.8, 0.02), name=f"board{k}")
    scene.add_sphere((0.74, 0.1, 0.45), 0.03, name="fruit")
    return scene


def _panda(arm: ck.Arm | None = None) -> ck.CollisionChecker:
    urdf = robot_file(PANDA_URDF)
    return ck.CollisionChecker(
        arm if arm is not None else robot_arm("panda"),
        _panda_scene(),
        package_dirs=[urdf.parents[4]],
        srdf=urdf.parents[1] / "srdf" / "panda.srdf",
    )


def _blocked_pairs(
    checker: ck.CollisionChecker, count: int, seed: int
) -> list[tuple[np.ndarray, np.ndarray]]:
    """``count`` free start/goal pairs whose straight segment collides."""
    arm = checker.arm
    rng = np.random.default_rng(seed)
    q = rng.uniform(arm.lower, arm.upper, (400, arm.n))
    free = q[checker.free(q)]
    out: list[tuple[np.ndarray, np.ndarray]] = []
    for a, b in itertools.pairwise(free[::2]):
        if len(out) == count:
            break
        if not checker.check_segment(a, b).ok:
            out.append((a, b))
    assert len(out) == count
    return out


@pytest.fixture(scope="module")
def panda() -> ck.CollisionChecker:
    return _panda()


@pytest.fixture(scope="module")
def row_problem() -> tuple[ck.CollisionChecker, np.ndarray]:
    """The cucumber arm from its home to before a fruit behind another: the line collides."""
    arm = ck.CucumberArm()
    row = ck.plant_row(seed=5)
    checker = ck.CollisionChecker(arm, row.scene)
    for center in row.fruit_centers:
        goal = np.asarray(arm.ik(center - (0.1, 0.0, 0.0)).q)
        if (
            np.isfinite(goal).all()
            and checker.free(goal)
            and not checker.check_segment(HOME, goal).ok
        ):
            return checker, goal
    raise AssertionError("no fruit whose straight approach collides")


@pytest.mark.parametrize("lazy", [False, True])
def test_the_same_seed_gives_the_same_path_and_statistics(
    panda: ck.CollisionChecker, lazy: bool
) -> None:
    for k, (a, b) in enumerate(_blocked_pairs(panda, 3, seed=1)):
        first = ck.plan_path(panda, a, b, timeout=30.0, seed=k, lazy=lazy)
        again = ck.plan_path(panda, a, b, timeout=30.0, seed=k, lazy=lazy)
        np.testing.assert_array_equal(first, again)
        assert (first.iterations, first.checks, first.nodes) == (
            again.iterations,
            again.checks,
            again.nodes,
        )
        assert first.iterations >= 1 and first.checks > 0 and first.nodes >= 3


@pytest.mark.parametrize("lazy", [False, True])
def test_every_path_passes_the_dense_exact_check_on_the_mimic_panda(
    panda: ck.CollisionChecker, lazy: bool
) -> None:
    # The example-robot-data Panda: meshes, its SRDF, and panda_finger_joint2 mimicking
    # joint1 (the planner expands each configuration onto the core's mimic-free model).
    assert panda.arm.n == 8
    for k, (a, b) in enumerate(_blocked_pairs(panda, 4, seed=2)):
        path = ck.plan_path(panda, a, b, timeout=30.0, seed=k, lazy=lazy)
        np.testing.assert_array_equal(path[[0, -1]], np.stack([a, b]))
        assert path.verified and dense_free(panda, path), k
        assert panda.arm.within_limits(path).all()


def test_lazy_trees_give_free_paths_among_a_row(
    row_problem: tuple[ck.CollisionChecker, np.ndarray],
) -> None:
    # The lazy search checks its nodes only, cuts a tree where a found path's proof fails
    # and goes on: its paths must pass the dense exact check as the eager search's do
    # (that it asks other configurations than the eager search, and fewer: the Panda's
    # test_the_lazy_proof_asks_fewer_checks_than_the_eager_search; among this row most
    # plans pass through one via before any tree grows).
    checker, goal = row_problem
    row = ck.plant_row(seed=5)
    arm = checker.arm
    for k, center in enumerate(row.fruit_centers):
        end = np.asarray(arm.ik(center - (0.1, 0.0, 0.0)).q)
        if not (np.isfinite(end).all() and checker.free(end)):
            continue
        for lazy_flag in (True, False):
            path = ck.plan_path(checker, HOME, end, timeout=30.0, seed=k, lazy=lazy_flag)
            np.testing.assert_array_equal(path[[0, -1]], np.stack([HOME, end]))
            assert path.verified and dense_free(checker, path), k
            assert arm.within_limits(path).all()
    for bad in (1, "yes", None, np.array([True])):
        with pytest.raises(ck.InvalidArgumentError, match="lazy"):
            ck.plan_path(checker, HOME, goal, lazy=bad)  # type: ignore[arg-type]
    flag = ck.plan_path(checker, HOME, goal, seed=1, lazy=np.bool_(False))  # type: ignore[arg-type]
    np.testing.assert_array_equal(flag, ck.plan_path(checker, HOME, goal, seed=1, lazy=False))


def test_the_lazy_proof_asks_fewer_checks_than_the_eager_search(
    panda: ck.CollisionChecker,
) -> None:
    # The lazy search proves a found path by the greedy pass (the tree segments a shortcut
    # skips are never proven) and grows from the roots lazily too: over blocked Panda
    # problems it must ask fewer configurations than proving every step as it grows, and
    # its paths must still pass the dense exact check with their ends kept exactly.
    lazy_checks = eager_checks = 0
    for k, (a, b) in enumerate(_blocked_pairs(panda, 6, seed=3)):
        lazy = ck.plan_path(panda, a, b, timeout=30.0, seed=k)
        eager = ck.plan_path(panda, a, b, timeout=30.0, seed=k, lazy=False)
        assert lazy.verified and dense_free(panda, lazy), k
        np.testing.assert_array_equal(lazy[[0, -1]], np.stack([a, b]))
        lazy_checks += lazy.checks
        eager_checks += eager.checks
    assert lazy_checks < eager_checks


def test_a_line_blocked_in_a_row_is_passed_through_one_via() -> None:
    # Before the trees, the planner tries the ends' middle with the first joint moved up
    # and down: among a plant row most blocked approaches pass so, as a path of 3
    # waypoints and 3 nodes (the ends and the via), which must be free on the dense
    # check and inside the limits like any other, the same for the same seed.
    arm = ck.CucumberArm()
    row = ck.plant_row(seed=5)
    checker = ck.CollisionChecker(arm, row.scene)
    through_via = 0
    for k, center in enumerate(row.fruit_centers):
        end = np.asarray(arm.ik(center - (0.1, 0.0, 0.0)).q)
        if not (np.isfinite(end).all() and checker.free(end)):
            continue
        if checker.check_segment(HOME, end).ok:
            continue
        path = ck.plan_path(checker, HOME, end, timeout=30.0, seed=k)
        assert path.verified and dense_free(checker, path), k
        assert arm.within_limits(path).all()
        assert path.iterations >= 1
        if path.nodes == 3:
            through_via += 1
            assert len(path) == 3 and path.iterations <= 4
            np.testing.assert_array_equal(path, ck.plan_path(checker, HOME, end, seed=k))
    assert through_via >= 1


def test_the_statistics_add_up(row_problem: tuple[ck.CollisionChecker, np.ndarray]) -> None:
    checker, goal = row_problem
    path = ck.plan_path(checker, HOME, goal, timeout=30.0, seed=0)
    assert 0.0 < path.time_to_first_solution <= path.planning_time
    assert 0.0 <= path.shortcut_time <= path.planning_time
    assert path.iterations >= 1 and path.checks >= path.iterations and path.nodes >= 3
    assert dense_free(checker, path)
    straight = ck.plan_path(ck.CollisionChecker(ck.CucumberArm(), ck.Scene()), HOME, goal)
    assert (straight.iterations, straight.nodes, straight.shortcut_time) == (0, 0, 0.0)
    assert straight.verified and straight.checks >= 3  # the two ends and the line's pieces


def _tight(loose: ck.CollisionChecker, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The configuration of ``a -> b`` where ``loose`` stops calling it free, on ``a``'s side.

    ``a`` is free for ``loose``, ``b`` is not: 50 halvings put the result within about
    1e-15 of the boundary, that is within nanometres of ``loose``'s margin.
    """
    lo, hi = 0.0, 1.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if loose.free(a + mid * (b - a)):
            lo = mid
        else:
            hi = mid
    tight: np.ndarray = a + lo * (b - a)
    return tight


def test_a_path_between_tight_ends_is_verified(panda: ck.CollisionChecker) -> None:
    # Both ends 30 um from an obstacle (the margin of `loose`, above the 10 um of GJK's slack
    # that every piece keeps): the trees' first steps are proven down to micrometres. The
    # final verification re-proves each tree segment by the very pieces its growth proved,
    # so a tight path is verified, never reported as a defect of the planner.
    loose = ck.CollisionChecker(
        panda.arm,
        panda.scene,
        margin=3e-5,
        package_dirs=[robot_file(PANDA_URDF).parents[4]],
        srdf=robot_file(PANDA_URDF).parents[1] / "srdf" / "panda.srdf",
    )
    rng = np.random.default_rng(7)
    q = rng.uniform(panda.arm.lower, panda.arm.upper, (200, panda.arm.n))
    hits = q[~loose.free(q)]
    solved = 0
    for k, (a, b) in enumerate(_blocked_pairs(loose, 3, seed=5)):
        ends = []
        for end, hit in ((a, hits[2 * k]), (b, hits[2 * k + 1])):
            tight = _tight(loose, end, hit)
            assert panda.free(tight) and not loose.free(tight + 1e-9 * (hit - end))
            ends.append(tight)
        try:
            path = ck.plan_path(panda, ends[0], ends[1], timeout=30.0, seed=k)
        except ck.PlanningFailed as error:  # a defect would raise here too: say which
            assert "verification" not in str(error), k
            continue
        assert path.verified and dense_free(panda, path), k
        solved += 1
    assert solved >= 2


def test_a_locked_finger_panda_plans() -> None:
    # The fingers fixed in the URDF (what locking a joint leaves in the model): 7 joints.
    urdf = robot_file(PANDA_URDF)
    text = urdf.read_text()
    for joint in ("panda_finger_joint1", "panda_finger_joint2"):
        text = re.sub(rf'(<joint name="{joint}" )type="prismatic"', r'\1type="fixed"', text)
    text = re.sub(r"\s*<mimic [^>]*/>", "", text)
    arm = ck.Arm.from_urdf(text, tool_frame="panda_hand")
    assert arm.n == 7
    checker = _panda(arm)
    for k, (a, b) in enumerate(_blocked_pairs(checker, 2, seed=3)):
        path = ck.plan_path(checker, a, b, timeout=30.0, seed=k)
        assert path.shape[1] == 7 and dense_free(checker, path)


@pytest.mark.parametrize("lazy", [False, True])
def test_the_timeout_holds_whatever_phase_it_falls_in(
    row_problem: tuple[ck.CollisionChecker, np.ndarray], lazy: bool
) -> None:
    # Timeouts from 10 us to 0.1 s end the search, the shortcuts or the verification: the
    # call returns within its timeout (and a little Python around the core), and what it
    # returns is free.
    checker, goal = row_problem
    for timeout in np.geomspace(1e-5, 0.1, 13):
        started = time.perf_counter()
        try:
            path = ck.plan_path(
                checker, HOME, goal, timeout=float(timeout), seed=3, step=0.01, lazy=lazy
            )
        except ck.PlanningFailed as failure:
            assert "timeout" in str(failure)
        else:
            assert dense_free(checker, path)
        assert time.perf_counter() - started < timeout + 0.1, timeout  # a loaded machine


def _run(script: str) -> str:
    done = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(script)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


# A one-joint stick whose only way from -0.8 to 0.8 rad passes through a post at 0 rad:
# no path exists, whatever the step.
_STICK = textwrap.dedent(
    """
    import time
    import numpy as np
    import cukekin as ck
    URDF = (
        '<robot name="stick"><link name="base"/><link name="arm"><collision>'
        '<origin xyz="0.25 0 0"/><geometry><box size="0.5 0.04 0.04"/></geometry>'
        '</collision></link><joint name="turn" type="revolute"><parent link="base"/>'
        '<child link="arm"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    arm = ck.Arm.from_urdf(URDF, tool_frame="arm")
    scene = ck.Scene()
    scene.add_sphere((0.4, 0.0, 0.0), 0.05, name="post")
    checker = ck.CollisionChecker(arm, scene)
    assert checker.free([-0.8]) and checker.free([0.8]) and not checker.free([0.0])
    """
)


@pytest.mark.parametrize(
    ("step", "lazy"),
    [(1e-9, False), (0.05, False), (50.0, False), (1e-9, True), (0.05, True), (50.0, True)],
)
def test_an_impossible_problem_stops_at_a_tiny_timeout(step: float, lazy: bool) -> None:
    # In a fresh process (no warm caches): each call ends within its timeout.
    script = _STICK + textwrap.dedent(
        f"""
        for timeout in (1e-4, 1e-3, 0.01, 0.05):
            started = time.perf_counter()
            try:
                ck.plan_path(checker, [-0.8], [0.8], timeout=timeout, step={step}, lazy={lazy})
            except ck.PlanningFailed as failure:
                print("failed", failure.argument, timeout, time.perf_counter() - started)
        """
    )
    out = _run(script)
    lines = [line.split() for line in out.splitlines()]
    assert len(lines) == 4, out
    for word, argument, timeout, elapsed in lines:
        assert (word, argument) == ("failed", "None")
        assert float(elapsed) < float(timeout) + 0.1, out  # a loaded machine


def test_ctrl_c_stops_the_planner() -> None:
    script = _STICK + textwrap.dedent(
        """
        print("ready", flush=True)
        try:
            ck.plan_path(checker, [-0.8], [0.8], timeout=60.0)
        except KeyboardInterrupt:
            print("interrupted", time.monotonic(), flush=True)
        """
    )
    code, out, err, sent = interrupt_script(script)
    assert code == 0, err
    word, when = out.split()
    assert word == "interrupted" and float(when) - sent < 1.0


def test_bad_options_name_the_argument(row_problem: tuple[ck.CollisionChecker, np.ndarray]) -> None:
    checker, goal = row_problem
    with pytest.raises(ck.InvalidArgumentError, match="seed"):
        ck.plan_path(checker, HOME, goal, seed=2**64)
    with pytest.raises(ck.InvalidArgumentError, match="shortcuts"):
        ck.plan_path(checker, HOME, goal, shortcuts=2**70)
    for name in ("step", "timeout"):
        for value in (math.nan, -1.0, 0.0):
            with pytest.raises(ck.CukekinError, match=name):
                ck.plan_path(checker, HOME, goal, **{name: value})  # type: ignore[arg-type]
    with pytest.raises(ck.CukekinError, match="q_start"):
        ck.plan_path(checker, np.full(4, np.nan), goal)
    with pytest.raises(ck.CukekinError, match="q_goal"):
        ck.plan_path(checker, HOME, goal[:3])
    # A huge step is fine: one long growth toward each sample, the usual path.
    path = ck.plan_path(checker, HOME, goal, step=1e3, timeout=60.0, seed=1)
    assert dense_free(checker, path)


def test_threads_change_the_time_not_the_path() -> None:
    # A UR5 (a capsule per link) from -6 to +6 rad on every joint: its motions sweep tens
    # of metres, 256 pieces and more, which the threads share; the verdicts, and so the
    # path, are the same on one thread and on two.
    from tests.robots import ur5_model

    arm = ck.Arm.from_model(ur5_model(), "tool0")
    scene = ck.Scene()
    scene.add_sphere((0.45, 0.2, 0.3), 0.1, name="ball")
    checker = ck.CollisionChecker(arm, scene)
    start, goal = np.full(6, -6.0), np.full(6, 6.0)
    start[2], goal[2] = -1.0, 1.0
    assert checker.free(start) and checker.free(goal)
    sweep = float((checker.motion_weights() @ np.abs(goal - start)).max())
    assert sweep / 0.08 >= 256  # [m] over the 8 cm pieces: the straight line is shared
    paths = []
    try:
        for threads in (1, 2):
            ck.set_num_threads(threads)
            paths.append(ck.plan_path(checker, start, goal, timeout=60.0, seed=4))
    finally:
        ck.set_num_threads(None)
    np.testing.assert_array_equal(paths[0], paths[1])
    assert paths[0].iterations == paths[1].iterations and dense_free(checker, paths[0])
    # The lazy trees' proofs cut a tree where they fail: serial, so the cut, and the path,
    # are the same on two threads (many seeds: a failed proof of 256 pieces or more).
    for seed in range(6):
        runs = []
        try:
            for threads in (1, 2):
                ck.set_num_threads(threads)
                runs.append(ck.plan_path(checker, start, goal, timeout=60.0, seed=seed))
        finally:
            ck.set_num_threads(None)
        np.testing.assert_array_equal(runs[0], runs[1])
        # (the checks may differ: the shortcuts' threads check pieces past a failure)
        assert (runs[0].iterations, runs[0].nodes) == (runs[1].iterations, runs[1].nodes)


def test_plans_on_python_threads_at_once_match_one_at_a_time(
    row_problem: tuple[ck.CollisionChecker, np.ndarray],
) -> None:
    from concurrent.futures import ThreadPoolExecutor

    checker, goal = row_problem
    alone = [ck.plan_path(checker, HOME, goal, timeout=60.0, seed=k) for k in range(6)]
    with ThreadPoolExecutor(3) as pool:
        together = list(
            pool.map(lambda k: ck.plan_path(checker, HOME, goal, timeout=60.0, seed=k), range(6))
        )
    for a, b in zip(alone, together, strict=True):
        np.testing.assert_array_equal(a, b)


def test_odd_arrays_are_read_as_configurations(
    row_problem: tuple[ck.CollisionChecker, np.ndarray],
) -> None:
    checker, goal = row_problem
    wide = np.zeros((4, 2))
    wide[:, 0] = HOME  # a strided view
    path = ck.plan_path(checker, wide[:, 0], list(goal), timeout=60.0, seed=0)
    np.testing.assert_array_equal(path, ck.plan_path(checker, HOME, goal, timeout=60.0, seed=0))
    with pytest.raises(ck.CukekinError, match="q_start"):
        ck.plan_path(checker, np.array([np.inf, 1.5, -1.5, 1.5]), goal)
    with pytest.raises(ck.CukekinError, match="q_start"):
        ck.plan_path(checker, "home", goal)


def test_plain_ends_are_refused_as_the_full_checks_refuse_them(
    row_problem: tuple[ck.CollisionChecker, np.ndarray],
) -> None:
    # Plain float64 (n,) ends take plan_path's one-pass check; whatever it does not pass
    # goes to the full checks, whose errors name the argument.
    checker, goal = row_problem
    arm = checker.arm
    outside = goal.copy()
    outside[1] = arm.upper[1] + 1e-3
    with pytest.raises(ck.JointLimitError, match="q_goal"):
        ck.plan_path(checker, HOME, outside)
    for bad in (np.nan, np.inf, -np.inf):
        q = HOME.copy()
        q[2] = bad
        with pytest.raises(ck.CukekinError, match="q_start"):
            ck.plan_path(checker, q, goal)
    with pytest.raises(ck.InvalidArgumentError, match="seed"):
        ck.plan_path(checker, HOME, goal, seed=True)  # a bool is no seed
    path = ck.plan_path(checker, HOME.astype(np.float32), goal, timeout=60.0, seed=0)
    np.testing.assert_array_equal(path[0], HOME.astype(np.float32).astype(np.float64))
    same = ck.plan_path(checker, HOME, goal, timeout=60.0, seed=0, step=0.05, shortcuts=50)
    np.testing.assert_array_equal(same, ck.plan_path(checker, HOME, goal, timeout=60, seed=0))
    assert not same.flags.writeable and not np.shares_memory(same, goal)
    with pytest.raises(ValueError, match="read-only"):
        same[0, 0] = 1.0


def test_a_pickled_path_keeps_its_statistics(
    row_problem: tuple[ck.CollisionChecker, np.ndarray],
) -> None:
    import pickle

    checker, goal = row_problem
    path = ck.plan_path(checker, HOME, goal, timeout=60.0, seed=2)
    copy = pickle.loads(pickle.dumps(path))
    np.testing.assert_array_equal(copy, path)
    for name in ("iterations", "checks", "nodes", "shortcut_time", "verified"):
        assert getattr(copy, name) == getattr(path, name)
    assert not copy.flags.writeable


def test_a_path_pickled_before_the_statistics_still_loads() -> None:
    from cukekin.collision._planner import _rebuild_path

    old = _rebuild_path(np.stack([HOME, HOME]), 0.01, 0.02, 3)  # (first, total, iterations)
    assert (old.time_to_first_solution, old.planning_time, old.iterations) == (0.01, 0.02, 3)
    assert old.checks == 0 and not old.verified and not old.flags.writeable


def test_the_core_refuses_ends_outside_the_limits_before_planning(
    row_problem: tuple[ck.CollisionChecker, np.ndarray],
) -> None:
    # plan_path hands plain float64 ends to the core unchecked: the core checks them against
    # the limits (status 6, nothing planned) on its own copy, and plan_path's full checks
    # then name the argument.
    from cukekin._core.plan import plan_path as core_plan
    from cukekin.collision import _planner

    checker, goal = row_problem
    arrays = _planner._arrays(checker)
    arm = checker.arm

    def status(start: np.ndarray, end: np.ndarray) -> tuple[int, int]:
        code, path, _, _ = core_plan(
            checker._core, start, end, *arrays, checker.margin, True, 0, 0.05, 50, 1.0, 1.0, False
        )
        return code, path.shape[0]

    assert status(HOME, goal)[0] == 0
    for k in range(arm.n):
        for bad in (arm.lower[k] - 1e-9, arm.upper[k] + 1e-9, np.nan, np.inf, -np.inf):
            q = HOME.copy()
            q[k] = bad
            assert status(q, goal) == (6, 0)
            assert status(HOME, q) == (6, 0)
            with pytest.raises(ck.CukekinError, match="q_goal"):
                ck.plan_path(checker, HOME, q)
    # On the limits themselves: accepted (as the full checks accept them).
    for k in range(arm.n):
        for limit in (arm.lower[k], arm.upper[k]):
            q = HOME.copy()
            q[k] = limit
            assert status(q, q)[0] in (0, 4)  # planned: free, or it collides


def test_the_path_keeps_the_ends_the_call_began_with(
    row_problem: tuple[ck.CollisionChecker, np.ndarray],
) -> None:
    # The core copies the ends before the GIL is released: another thread writing the
    # caller's arrays during the plan cannot make the path start where it was not checked.
    import threading

    checker, goal = row_problem
    start = HOME.copy()
    stop = threading.Event()

    def scribble() -> None:
        while not stop.is_set():
            start[0] = 9.0  # outside the limits, and back
            start[0] = HOME[0]

    thread = threading.Thread(target=scribble)
    thread.start()
    try:
        for seed in range(20):
            try:
                path = ck.plan_path(checker, start, goal, timeout=60.0, seed=seed)
            except ck.JointLimitError:
                continue  # read while written: refused, as it should be
            np.testing.assert_array_equal(path[0], HOME)
            assert dense_free(checker, path)
    finally:
        stop.set()
        thread.join()
