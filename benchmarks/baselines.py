r"""Planners side by side on :mod:`benchmarks.planning_problems`, in one run, on one thread.

Tools (each where it applies; a tool that is not installed is reported and skipped):

* ``vamp``: VAMP's RRTConnect on its own Panda sphere model, the same scene put in
  its environment (cuboids, z-aligned capsules for the stems, spheres for the
  fruit), then its ``simplify``; Panda only.
* ``roboplan``: roboplan's RRT-Connect (Pinocchio + coal on the meshes) with a
  0.005 rad collision step, then its ``PathShortcutter`` (0.005 rad); the Panda
  and the UR5 (they have a URDF; the cucumber arm's gripper is cukekin's own).
* ``ompl``: OMPL's RRTConnect with a validity checker calling cukekin's
  ``CollisionChecker.free`` one state at a time (motions checked every 0.005 rad),
  then ``simplifySolution``.
* ``cukekin``: ``cukekin.plan_path`` (its own shortcuts; the raw tree path is
  not returned, so only the returned path is checked). A line after its row gives
  its checks and iterations per plan (``PlannedPath.checks``): counts that do not
  depend on the machine's load.

Every tool gets 1 s per problem for planning and its simplification together;
a path returned later counts as unsolved. Every returned path (raw and
simplified) is checked every 0.005 rad by :class:`~benchmarks.planning_problems.ExactChecker`
(Pinocchio + coal on the meshes, not cukekin's checker). The table gives the
solved count (a path returned in time, free or not), the median and
90th-percentile wall time over the solved problems, the median CPU time
(this process's: nearer the unloaded wall time when other processes share the
cores), the paths that collide under
that check, and the returned paths that leave the URDF's joint limits (VAMP's
own Panda limits are wider: by 0.07 rad at every joint, 0.16 rad at joint 4's upper).

Usage::

    python -m benchmarks.baselines            # every set, every tool installed
    python -m benchmarks.baselines --quick    # a smoke run: 4 Panda and 2 cucumber problems
    python -m benchmarks.baselines --tools cukekin,ompl --sets panda

Installing the baselines: roboplan is in the ``bench`` extra and its lock
(``make bench`` installs requirements/bench.txt into .venv).

VAMP 0.6.4 from PyPI's sdist, built offline: its CMake fetches CPM.cmake and,
through CPM, nigh, pdqsort, SIMDxorshift and nanobind (with its robin_map
submodule). Put them in a folder D at the commits VAMP names
(``cmake/Dependencies.cmake``, ``cmake/Python.cmake`` of tag v0.6.4):
``D/nigh`` at kavrakilab/nigh 97130999440647c204e0265d05a997dbd8da4e70,
``D/pdqsort`` at orlp/pdqsort b1ef26a55cdb60d236a5cb199c4234c704f46726,
``D/SIMDxorshift`` at lemire/SIMDxorshift 857c1a01df53cf1ee1ae8db3238f0ef42ef8e490,
``D/nanobind`` at wjakob/nanobind 9a25aed8a7edfe60ef9ad1c911e57667bc4916c4 with
``D/nanobind/ext/robin_map`` at Tessil/robin-map 4ec1bf19c6a96125ea22062f38c2cf5b958e448e,
and CPM.cmake v0.40.1 (its ``cmake/CPM.cmake`` with ``1.0.0-development-version``
replaced by ``0.40.1``: sha256 117cbf27...ec, the hash VAMP expects, so CMake
skips the download) at ``D/vampbuild/cmake/CPM.cmake``. Then::

    EIGEN=.venv/lib/python3.11/site-packages/cmeel.prefix/share/eigen3/cmake
    CMAKE_ARGS="-DVAMP_ARCH=-march=x86-64-v3 -DVAMP_ROBOT_MODULES=panda \
      -DVAMP_ROBOT_STRUCTS=Panda -DEigen3_DIR=$PWD/$EIGEN \
      -DCPM_nigh_SOURCE=$D/nigh -DCPM_pdqsort_SOURCE=$D/pdqsort \
      -DCPM_SIMDxorshift_SOURCE=$D/SIMDxorshift -DCPM_nanobind_SOURCE=$D/nanobind" \
    .venv/bin/python -m pip install --no-deps --no-binary vamp-planner \
      vamp-planner==0.6.4 --config-settings=build-dir=$D/vampbuild

(``-march=x86-64-v3``: AVX2; an AVX-512 build was reported to crash in ``add_cuboid``.)
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

# One thread for every tool, set before any of them starts a pool.
os.environ["CUKEKIN_NUM_THREADS"] = "1"
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

import cukekin as ck

from . import planning_problems as pp

TIMEOUT = 1.0  # [s] per problem, planning and simplification together
STEP = 0.005  # [rad] the collision step of roboplan, OMPL and the exact check
TOOLS = ("vamp", "roboplan", "ompl", "cukekin")


@dataclass
class Outcome:
    """One tool on one problem."""

    solved: bool
    seconds: float  # planning and simplification [s], wall clock
    cpu_seconds: float  # the same in this process's CPU time [s] (steadier under load)
    raw: np.ndarray | None = None  # the planner's path before simplification, where it gives it
    simplified: np.ndarray | None = None  # the returned path


Planner = Callable[[pp.Problem], Outcome]


def _timed(call: Callable[[], tuple[np.ndarray | None, np.ndarray | None]]) -> Outcome:
    start, cpu = time.perf_counter(), time.process_time()
    try:
        raw, simplified = call()
    except (ck.PlanningFailed, RuntimeError):
        return Outcome(False, time.perf_counter() - start, time.process_time() - cpu)
    seconds, cpu_seconds = time.perf_counter() - start, time.process_time() - cpu
    solved = simplified is not None and seconds <= TIMEOUT
    return Outcome(solved, seconds, cpu_seconds, raw, simplified)


# --- VAMP ---------------------------------------------------------------------------------


def _euler_xyz(r: np.ndarray) -> list[float]:
    """VAMP's Euler XYZ angles [rad] of rotation ``r``: ``r = Rz(c) Ry(b) Rx(a)``."""
    return [
        math.atan2(r[2, 1], r[2, 2]),
        math.asin(max(-1.0, min(1.0, -r[2, 0]))),
        math.atan2(r[1, 0], r[0, 0]),
    ]


def _vamp_environment(scene: ck.Scene) -> Any:
    import pinocchio as pin
    import vamp

    env = vamp.Environment()
    for o in scene.obstacles:
        if isinstance(o, ck.BoxObstacle):
            euler = _euler_xyz(np.array(o.rotation_matrix))
            env.add_cuboid(vamp.Cuboid(list(o.center), euler, [s / 2 for s in o.size]))
        elif isinstance(o, ck.SphereObstacle):
            env.add_sphere(vamp.Sphere(list(o.center), o.radius))
        elif isinstance(o, ck.CapsuleObstacle):
            # VAMP 0.6.4's Cylinder(endpoint1, endpoint2, radius) assigns into an
            # unconstructed object and crashes: the centre, orientation and length form.
            p0, p1 = np.array(o.p0), np.array(o.p1)
            length = float(np.linalg.norm(p1 - p0))
            z = np.array([0.0, 0.0, 1.0])
            r = pin.Quaternion.FromTwoVectors(z, (p1 - p0) / length).matrix()
            center = list((p0 + p1) / 2)
            env.add_capsule(vamp.Cylinder(center, _euler_xyz(r), o.radius, length))
        else:
            raise TypeError(f"VAMP: no shape for {type(o).__name__}")
    return env


def vamp_planner(problems: Sequence[pp.Problem]) -> Planner:
    """VAMP's RRTConnect and simplify on the problems' scene (the Panda only)."""
    import vamp

    envs: dict[int, Any] = {}
    settings = vamp.RRTCSettings()
    settings.range = vamp.ROBOT_RRT_RANGES["panda"]
    simplify = vamp.SimplifySettings()

    def plan(problem: pp.Problem) -> Outcome:
        env = envs.setdefault(id(problem.checker), _vamp_environment(problem.checker.scene))
        rng = vamp.panda.xorshift()
        rng.skip(int(problems.index(problem)))

        def call() -> tuple[np.ndarray | None, np.ndarray | None]:
            start = problem.start.astype(np.float32)
            goal = problem.goal.astype(np.float32)
            result = vamp.panda.rrtc(start, goal, env, settings, rng)
            if not result.solved:
                return None, None
            raw = np.asarray(result.path.numpy(), dtype=np.float64)
            simple = vamp.panda.simplify(result.path, env, simplify, rng)
            return raw, np.asarray(simple.path.numpy(), dtype=np.float64)

        return _timed(call)

    return plan


def vamp_refused(problems: Sequence[pp.Problem]) -> list[str]:
    """The ends that VAMP's sphere model calls colliding, as "k: start" or "k: goal"."""
    import vamp

    envs: dict[int, Any] = {}
    out = []
    for k, p in enumerate(problems):
        env = envs.setdefault(id(p.checker), _vamp_environment(p.checker.scene))
        for end, q in (("start", p.start), ("goal", p.goal)):
            if not vamp.panda.validate(q.astype(np.float32), env):
                out.append(f"{k}: {end}")
    return out


# --- roboplan -----------------------------------------------------------------------------


def _roboplan_scene(problem: pp.Problem) -> Any:
    import pinocchio as pin
    import roboplan.core as rc

    assert problem.urdf is not None and problem.srdf is not None
    dirs = [str(d) for d in pp.package_dirs()]
    scene = rc.Scene(problem.robot, rc.loadUrdfSceneDescription(str(problem.urdf), dirs))
    scene.importSrdf(problem.srdf.read_text())
    color = np.array([0.5, 0.5, 0.5, 1.0])
    names: list[str] = []
    for o in problem.checker.scene.obstacles:
        place = np.eye(4)
        if isinstance(o, ck.BoxObstacle):
            place[:3, :3], place[:3, 3] = np.array(o.rotation_matrix), o.center
            scene.addBoxGeometry(o.name, "universe", rc.Box(*o.size), place, color)
            names.append(o.name)
        elif isinstance(o, ck.SphereObstacle):
            place[:3, 3] = o.center
            scene.addSphereGeometry(o.name, "universe", rc.Sphere(o.radius), place, color)
            names.append(o.name)
        elif isinstance(o, ck.CapsuleObstacle):
            # roboplan has no capsule: a cylinder and a sphere at each end are one exactly.
            p0, p1 = np.array(o.p0), np.array(o.p1)
            length = float(np.linalg.norm(p1 - p0))
            z = np.array([0.0, 0.0, 1.0])
            place[:3, :3] = pin.Quaternion.FromTwoVectors(z, (p1 - p0) / length).matrix()
            place[:3, 3] = (p0 + p1) / 2
            scene.addCylinderGeometry(
                o.name, "universe", rc.Cylinder(o.radius, length), place, color
            )
            for end, p in (("/0", p0), ("/1", p1)):
                ball = np.eye(4)
                ball[:3, 3] = p
                scene.addSphereGeometry(o.name + end, "universe", rc.Sphere(o.radius), ball, color)
            names += [o.name, o.name + "/0", o.name + "/1"]
        else:
            raise TypeError(f"roboplan: no shape for {type(o).__name__}")
    scene.setCollisions(list(itertools.combinations(names, 2)), False)  # obstacles among themselves
    return scene


def roboplan_planner(problems: Sequence[pp.Problem]) -> Planner:
    """Roboplan's RRT-Connect (0.005 rad collision step) and its path shortcutter."""
    import roboplan.core as rc
    import roboplan.rrt as rr

    scenes: dict[int, Any] = {}

    def plan(problem: pp.Problem) -> Outcome:
        scene = scenes.get(id(problem.checker))
        if scene is None:
            scene = scenes[id(problem.checker)] = _roboplan_scene(problem)
        names = scene.getJointNames()
        options = rr.RRTOptions(
            collision_check_step_size=STEP,
            max_planning_time=TIMEOUT,
            rrt_connect=True,
            max_nodes=1_000_000,
        )
        planner = rr.RRT(scene, options)
        planner.setRngSeed(int(problems.index(problem)))
        shortcutter = rc.PathShortcutter(
            scene, rc.PathShortcuttingOptions(max_step_size=STEP, seed=problems.index(problem))
        )

        def call() -> tuple[np.ndarray | None, np.ndarray | None]:
            path = planner.plan(
                rc.JointConfiguration(names, problem.start),
                rc.JointConfiguration(names, problem.goal),
            )
            raw = np.array(path.positions, dtype=np.float64)
            return raw, np.array(shortcutter.shortcut(path).positions, dtype=np.float64)

        return _timed(call)

    return plan


# --- OMPL ---------------------------------------------------------------------------------


def ompl_planner(problems: Sequence[pp.Problem]) -> Planner:
    """OMPL's RRTConnect on cukekin's ``free()``, then ``simplifySolution``."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)

    def plan(problem: pp.Problem) -> Outcome:
        checker = problem.checker
        arm = checker.arm
        n = arm.n
        ou.RNG.setSeed(problems.index(problem) + 1)
        space = ob.RealVectorStateSpace(n)
        bounds = ob.RealVectorBounds(n)
        for i in range(n):
            bounds.setLow(i, float(arm.lower[i]))
            bounds.setHigh(i, float(arm.upper[i]))
        space.setBounds(bounds)
        setup = og.SimpleSetup(space)
        buffer = np.empty(n)

        def valid(state: Any) -> bool:
            for i in range(n):
                buffer[i] = state[i]
            return bool(checker.free(buffer))

        setup.setStateValidityChecker(valid)
        info = setup.getSpaceInformation()
        info.setStateValidityCheckingResolution(STEP / space.getMaximumExtent())
        a, b = space.allocState(), space.allocState()
        for i in range(n):
            a[i], b[i] = float(problem.start[i]), float(problem.goal[i])
        setup.setStartAndGoalStates(a, b)
        setup.setPlanner(og.RRTConnect(info))

        def states() -> np.ndarray:
            path = setup.getSolutionPath()
            count = path.getStateCount()
            return np.array([[path.getState(k)[i] for i in range(n)] for k in range(count)])

        def call() -> tuple[np.ndarray | None, np.ndarray | None]:
            started = time.perf_counter()
            if not bool(setup.solve(TIMEOUT)) or not setup.haveExactSolutionPath():
                return None, None
            raw = states()
            setup.simplifySolution(max(0.0, TIMEOUT - (time.perf_counter() - started)))
            return raw, states()

        return _timed(call)

    return plan


# --- cukekin ------------------------------------------------------------------------------


LAZY: dict[str, bool] = {}  # plan_path's lazy keyword where --lazy or --no-lazy set it


def cukekin_planner(problems: Sequence[pp.Problem]) -> Planner:
    """``cukekin.plan_path`` with the 1 s timeout, seeded by the problem's index.

    A checker's one-time setup for planning (its sweep bounds, computed by its first
    ``plan_path``) is done before the timing, by a plan from the start to itself, as
    VAMP's environment is built before its timing.
    """
    ready: set[int] = set()

    def plan(problem: pp.Problem) -> Outcome:
        seed = problems.index(problem)
        if id(problem.checker) not in ready:
            ck.plan_path(problem.checker, problem.start, problem.start)
            ready.add(id(problem.checker))

        def call() -> tuple[np.ndarray | None, np.ndarray | None]:
            path = ck.plan_path(
                problem.checker, problem.start, problem.goal, timeout=TIMEOUT, seed=seed, **LAZY
            )
            return None, path  # a PlannedPath: its statistics stay on it

        return _timed(call)

    return plan


PLANNERS: dict[str, Callable[[Sequence[pp.Problem]], Planner]] = {
    "vamp": vamp_planner,
    "roboplan": roboplan_planner,
    "ompl": ompl_planner,
    "cukekin": cukekin_planner,
}
APPLIES = {"vamp": {"panda"}, "roboplan": {"panda", "ur5"}}  # others: every robot


def installed(tool: str) -> bool:
    """Whether the tool's Python package imports."""
    module = {"vamp": "vamp", "roboplan": "roboplan.rrt", "ompl": "ompl.geometric"}.get(tool)
    if module is None:
        return True
    try:
        __import__(module)
    except ImportError:
        return False
    return True


@dataclass
class Row:
    """One tool on one problem set: the table's row."""

    problems: str
    tool: str
    outcomes: list[Outcome]
    raw_colliding: int | None  # None: the tool returns no raw path
    colliding: int
    outside_limits: int  # returned paths leaving the URDF's joint limits

    def cells(self) -> list[str]:
        """The cells: set, tool, solved, times [ms], colliding paths, paths off the limits."""
        solved = [o.seconds for o in self.outcomes if o.solved]
        cpu = [o.cpu_seconds for o in self.outcomes if o.solved]
        median = f"{1e3 * float(np.median(solved)):.3g}" if solved else "-"
        p90 = f"{1e3 * float(np.percentile(solved, 90)):.3g}" if solved else "-"
        median_cpu = f"{1e3 * float(np.median(cpu)):.3g}" if cpu else "-"
        raw = "-" if self.raw_colliding is None else str(self.raw_colliding)
        return [
            self.problems,
            self.tool,
            f"{len(solved)}/{len(self.outcomes)}",
            median,
            p90,
            median_cpu,
            raw,
            str(self.colliding),
            str(self.outside_limits),
        ]


def plan_statistics(row: Row) -> str:
    """The counts of `plan_path` over a row's solved problems: checks and iterations per plan.

    The checks (configurations the checker was asked about) do not depend on the
    machine's load: they compare two versions of the planner where times cannot.
    """
    # A path returned past the timeout is unsolved (``_timed``): its counts are left out.
    paths = [
        o.simplified for o in row.outcomes if o.solved and isinstance(o.simplified, ck.PlannedPath)
    ]
    if not paths:
        return f"# cukekin on {row.problems}: no path"
    checks = np.array([p.checks for p in paths])
    iterations = np.array([p.iterations for p in paths])
    return (
        f"# cukekin on {row.problems}: checks per plan median {np.median(checks):.0f}, "
        f"p90 {np.percentile(checks, 90):.0f}, total {checks.sum()}; iterations median "
        f"{np.median(iterations):.0f}, total {iterations.sum()}"
    )


def run(name: str, problems: Sequence[pp.Problem], tool: str) -> Row:
    """Plan every problem with one tool and check every returned path exactly."""
    plan = PLANNERS[tool](problems)
    outcomes = [plan(p) for p in problems]
    raw_colliding, colliding, outside, has_raw = 0, 0, 0, False
    for problem, outcome in zip(problems, outcomes, strict=True):
        if outcome.raw is not None:
            has_raw = True
            raw_colliding += not problem.exact.path_free(outcome.raw)
        if outcome.simplified is not None:
            colliding += not problem.exact.path_free(outcome.simplified)
            outside += not problem.exact.path_within_limits(outcome.simplified)
    return Row(name, tool, outcomes, raw_colliding if has_raw else None, colliding, outside)


HEADER = [
    "problems",
    "tool",
    "solved",
    "median [ms]",
    "p90 [ms]",
    "median CPU [ms]",
    "raw paths colliding",
    "returned paths colliding",
    "returned paths outside the limits",
]


def table(rows: Sequence[Row]) -> str:
    """A Markdown table of the rows."""
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(r.cells()) + " |" for r in rows]
    return "\n".join(lines)


def cross_check(problems: Sequence[pp.Problem], count: int, seed: int = 0) -> tuple[int, int]:
    """The exact check's filter against coal on every pair, and cukekin against both.

    Args:
        problems: A set (its first problem's checkers are used).
        count: Random configurations within the limits.
        seed: Their seed.

    Returns:
        (configurations where the filtered and unfiltered exact checks differ,
        configurations where cukekin's ``free()`` differs from the exact check).
    """
    exact, checker = problems[0].exact, problems[0].checker
    q = np.random.default_rng(seed).uniform(
        checker.arm.lower, checker.arm.upper, (count, checker.arm.n)
    )
    filtered = np.array([exact.free(x) for x in q])
    every = np.array([exact.free_all_pairs(x) for x in q])
    ours = checker.free(q)
    return int((filtered != every).sum()), int((ours != filtered).sum())


def problem_sets(quick: bool, held_out: bool) -> dict[str, Callable[[], list[pp.Problem]]]:
    """The sets by name: the benchmark's (seed 0) and, with ``held_out``, seed 1's."""
    if quick:
        return {
            "panda": lambda: pp.panda_problems(4, 3, seed=0),
            "cucumber": lambda: pp.cucumber_problems(2, seed=0),
        }
    sets: dict[str, Callable[[], list[pp.Problem]]] = {
        "panda": lambda: pp.panda_problems(40, 30, seed=0),
        "ur5": lambda: pp.ur5_problems(6, seed=0),
        "cucumber": lambda: pp.cucumber_problems(12, seed=0),
    }
    if held_out:
        sets |= {
            "panda-held-out": lambda: pp.panda_problems(40, 30, seed=1),
            "ur5-held-out": lambda: pp.ur5_problems(6, seed=1),
            "cucumber-held-out": lambda: pp.cucumber_problems(12, seed=100),
        }
    return sets


def main(argv: Sequence[str] | None = None) -> int:
    """Run the sets and tools asked for and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run (few problems)")
    parser.add_argument("--tools", default=",".join(TOOLS), help="comma-separated tools")
    parser.add_argument("--sets", default="", help="comma-separated problem sets (all: empty)")
    parser.add_argument("--held-out", action="store_true", help="also the held-out sets")
    parser.add_argument(
        "--cross-check",
        type=int,
        default=None,
        help="random configurations per set on which the exact check's filter is checked "
        "against coal on every pair (default: 200 with --quick, else 0)",
    )
    parser.add_argument(
        "--lazy",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="cukekin's lazy trees on or off (default: plan_path's default)",
    )
    args = parser.parse_args(argv)
    LAZY.clear()
    if args.lazy is not None:
        LAZY["lazy"] = args.lazy
    if args.cross_check is not None and args.cross_check < 0:
        parser.error(f"--cross-check: a count >= 0 expected, got {args.cross_check}")
    tools = [t for t in args.tools.split(",") if t]
    unknown = [t for t in tools if t not in PLANNERS]
    if unknown:
        parser.error(f"unknown tools {unknown}; choose from {list(PLANNERS)}")
    sets = problem_sets(args.quick, args.held_out)
    wanted = [s for s in args.sets.split(",") if s] or list(sets)
    missing = [s for s in wanted if s not in sets]
    if missing:
        parser.error(f"unknown sets {missing}; choose from {list(sets)}")
    print(
        f"# {platform.machine()}, Python {platform.python_version()}, one thread, {TIMEOUT} s"
        + (f", lazy={args.lazy}" if args.lazy is not None else "")
    )
    for tool in tools:
        if not installed(tool):
            print(f"# {tool}: not installed, skipped (see this module's docstring)")
    rows: list[Row] = []
    for name in wanted:
        try:
            problems = sets[name]()
        except Exception as error:  # one set's failure must not hide the others'
            print(f"# {name}: no problems: {type(error).__name__}: {error}", flush=True)
            continue
        robot = problems[0].robot if problems else ""
        blocked = sum(p.line_collides for p in problems)
        print(
            f"# {name}: {len(problems)} problems, {blocked} with a colliding straight line",
            flush=True,
        )
        checks = args.cross_check if args.cross_check is not None else 200 * args.quick
        if checks and problems:
            filter_wrong, ours_wrong = cross_check(problems, checks)
            print(
                f"# {name}: on {checks} configurations the exact check differs from coal on "
                f"every pair at {filter_wrong}, cukekin's free() from it at {ours_wrong}",
                flush=True,
            )
            if filter_wrong:
                raise AssertionError("the exact check's filter changed an answer")
        for tool in tools:
            if installed(tool) and robot in APPLIES.get(tool, {robot}):
                try:
                    rows.append(run(name, problems, tool))
                except Exception as error:  # one tool's failure must not hide the others'
                    print(f"# {tool} on {name}: {type(error).__name__}: {error}", flush=True)
                    continue
                print("| " + " | ".join(rows[-1].cells()) + " |", flush=True)
                if tool == "cukekin":
                    print(plan_statistics(rows[-1]), flush=True)
                if tool == "vamp":
                    solved = [k for k, o in enumerate(rows[-1].outcomes) if o.solved]
                    refused = vamp_refused(problems)
                    print(
                        f"# vamp: ends its spheres call colliding (free on the meshes): "
                        f"{', '.join(refused) or 'none'}; solved: {solved}",
                        flush=True,
                    )
    print()
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
