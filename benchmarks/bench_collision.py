"""Collision checks and planning among the plants, each against its baseline in the same run.

* ``CollisionFree``: batched ``CollisionChecker.free`` against a Python loop over
  ``pinocchio.computeCollisions`` (stopping at the first collision, as ``free``
  does) on the same geometry (``tests.collision_oracle.geometry_model``), on a plant
  row, a plant row with 10^3 extra obstacles (leaves, as spheres) and the UR5 of
  example-robot-data (its collision meshes, the SRDF's disabled pairs, the default
  gripper) before a plant row; a plant row
  with 10^4 of them and a cloud of 10^5 points are timed without the baseline
  (Pinocchio's ``addGeometryObject`` is quadratic in the object count: 10^4
  objects take over ten minutes to add), their results checked for consistency
  and against the nearest point of the cloud instead.
* ``CollisionFreeSpheres``: ``free`` with the sphere models (spheres.cpp) against the
  checker before them (``PRUNE_CAPSULES``: the AABB tree and capsule bounds only) in
  the same run, batched and one configuration at a time, on the Panda scene
  (tests/panda_scene.py: example-robot-data's Panda with its meshes and SRDF, a
  table, a 7-box shelf, 6 stems, 6 fruit) and the cucumber arm among a plant row;
  and the fixed cost of a one-configuration call beyond its check.
* ``CollisionFused``: the fused kernel (collision/fused.cpp: FK and sphere tests of 8
  configurations at once) in front of the exact path, against the same checker without
  it (``PRUNE_UNFUSED``) and a Python loop over ``computeCollisions``, in the same run, on
  one thread in CPU time: batches, the compiled single-configuration loop (the rows of
  ``first_not_free`` over free rows, no Python per row), the Python single call, and
  edges of 32 rows stopped at their first colliding row (``first_not_free``) against
  ``free`` of every row; and the share of rows the balls alone decide: proven free by
  the outer balls, proven colliding by the inner ones (collision/inner.hpp).
* ``CollisionClearance``: batched ``clearance`` against ``computeDistances``.
* ``Planning``: ``plan_path`` (the compiled planner) against the Python planner it
  replaced (``cukekin.collision._planner_py``) and OMPL's RRTConnect (the ``bench``
  extra, with a Python validity checker calling the same checker one state at a time),
  each problem 2 s: the cucumber arm on plant-row problems from a home configuration to
  10 cm in front of a fruit (half of them where the straight joint-space line collides),
  the UR5 with its meshes and the default gripper before a plant row, and the
  example-robot-data Panda (meshes, SRDF, mimic finger) among a table and a shelf
  between seeded free configurations. Per planner: success (a path that is
  collision-free on a dense check, joint steps of 0.002 rad), median and 90th
  percentile time, and the paths returned that fail the dense check.
"""

from __future__ import annotations

import itertools
import math
import os
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from tests.collision_oracle import Oracle
from tests.panda_scene import panda_checker

import cukekin as ck
from cukekin._core import col
from cukekin._core.col import PRUNE_CAPSULES, PRUNE_FUSED, PRUNE_SPHERES, PRUNE_UNFUSED

from ._timing import median_seconds
from .bench_any_urdf import _urdf_path

HOME = np.array([-1.5, 1.5, -1.5, 1.5])  # parked: turned along the row, wrist up
DENSE = 0.002  # [rad] joint step of the success check
BATCH = 4096
PLAN_TIMEOUT = 2.0  # [s] per problem, both planners
PROBLEMS = 12


def _scene(name: str) -> ck.Scene:
    scene = ck.plant_row(plants=7, fruit_per_plant=3, seed=0).scene
    rng = np.random.default_rng(1)
    if name.startswith("row+"):
        count = {"row+1e3": 1_000, "row+1e4": 10_000}[name]
        centers = rng.uniform((0.9, -2.0, 0.0), (3.0, 2.0, 2.0), (count, 3))
        for k, c in enumerate(centers):
            scene.add_sphere(c, 0.01, name=f"leaf{k}")
    elif name == "cloud1e5":
        scene = ck.Scene()
        scene.add_points(rng.uniform((0.7, -1.0, 0.0), (1.2, 1.0, 1.6), (100_000, 3)), 0.004)
    return scene


def _checker(scene: str) -> ck.CollisionChecker:
    """The cucumber arm among the scene, the Panda scene, or the UR5 before a plant row."""
    if scene == "panda":
        return panda_checker()
    if scene != "ur5+row":
        return ck.CollisionChecker(ck.CucumberArm(), _scene(scene))
    urdf = _urdf_path("ur5")
    arm = ck.Arm.from_urdf(urdf, "tool0")
    row = ck.plant_row(row_distance=0.45, plants=7, fruit_per_plant=3, seed=0).scene
    srdf = urdf.parents[1] / "srdf" / "ur5.srdf"
    gripper = ck.default_end_effector(arm)  # asked for (a UR5 gets none unasked): as measured
    return ck.CollisionChecker(
        arm, row, package_dirs=[urdf.parents[4]], srdf=srdf, end_effector=gripper
    )


def _configs(arm: ck.Arm, count: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(arm.lower, arm.upper, (count, arm.n))


def _one_thread_cpu_seconds(call: Callable[[], object], repeat: int = 5) -> float:
    """Median CPU time [s] of ``call`` on one thread (CUKEKIN_NUM_THREADS=1).

    CPU time moves less than wall time when other processes share the cores.
    """
    saved = os.environ.get("CUKEKIN_NUM_THREADS")
    os.environ["CUKEKIN_NUM_THREADS"] = "1"
    try:
        times = []
        for _ in range(repeat):
            start = time.process_time()
            call()
            times.append(time.process_time() - start)
    finally:
        if saved is None:
            del os.environ["CUKEKIN_NUM_THREADS"]
        else:
            os.environ["CUKEKIN_NUM_THREADS"] = saved
    return float(np.median(times))


BASELINE = {
    "row": 400,
    "row+1e3": 40,
    "ur5+row": 200,
    "panda": 100,
}  # configurations of the Python loop


class CollisionFree:
    """Batched free() against a Python loop over pinocchio.computeCollisions."""

    params = ["row", "row+1e3", "row+1e4", "cloud1e5", "ur5+row", "panda"]
    param_names = ["scene"]

    def setup(self, scene: str) -> None:
        self.checker = _checker(scene)
        self.arm = self.checker.arm
        self.scene = self.checker.scene
        self.q = _configs(self.arm, BATCH, 0)
        self.loop_q = self.q[: BASELINE.get(scene, 0)]
        self.reference = Oracle(self.checker) if scene in BASELINE else None

    def time_free(self, scene: str) -> None:
        self.checker.free(self.q)

    def track_checks_per_second(self, scene: str) -> float:
        return BATCH / median_seconds(lambda: self.checker.free(self.q))

    track_checks_per_second.unit = "checks/s"  # type: ignore[attr-defined]

    def track_pinocchio_loop_checks_per_second(self, scene: str) -> float:
        reference = self.reference
        if reference is None:
            return math.nan
        return len(self.loop_q) / median_seconds(lambda: reference.free(self.loop_q), repeat=3)

    track_pinocchio_loop_checks_per_second.unit = "checks/s"  # type: ignore[attr-defined]

    def track_speedup_vs_pinocchio_loop(self, scene: str) -> float:
        reference = self.reference
        if reference is None:
            return math.nan
        ours = median_seconds(lambda: self.checker.free(self.q)) / BATCH
        loop = median_seconds(lambda: reference.free(self.loop_q), repeat=3)
        return loop / len(self.loop_q) / ours

    track_speedup_vs_pinocchio_loop.unit = "x"  # type: ignore[attr-defined]

    def track_one_thread_cpu_speedup_vs_pinocchio_loop(self, scene: str) -> float:
        """The same ratio in CPU time, free() on one thread (steadier on a loaded machine)."""
        reference = self.reference
        if reference is None:
            return math.nan
        ours = _one_thread_cpu_seconds(lambda: self.checker.free(self.q)) / BATCH
        loop = _one_thread_cpu_seconds(lambda: reference.free(self.loop_q), 3)
        return loop / len(self.loop_q) / ours

    track_one_thread_cpu_speedup_vs_pinocchio_loop.unit = "x"  # type: ignore[attr-defined]

    def track_collision_free_percent(self, scene: str) -> float:
        return 100.0 * float(self.checker.free(self.q).mean())

    track_collision_free_percent.unit = "%"  # type: ignore[attr-defined]

    def teardown(self, scene: str) -> None:
        if self.reference is not None:
            ours = self.checker.free(self.loop_q)
            if not np.array_equal(ours, self.reference.free(self.loop_q)):
                raise AssertionError(f"{scene}: free() disagrees with pinocchio.computeCollisions")
            return
        q = self.q[:256]
        free, clearance = self.checker.free(q), self.checker.clearance(q)
        if not np.array_equal(free, clearance > 0.0):
            raise AssertionError(f"{scene}: free() disagrees with clearance() > 0")
        points = np.concatenate(
            [
                o.points if isinstance(o, ck.PointsObstacle) else np.array([o.center])
                for o in self.scene.obstacles
                if isinstance(o, (ck.PointsObstacle, ck.SphereObstacle))
            ]
        )
        tips = self.arm.fk(q)[:, :3, 3]
        nearest = np.array([np.linalg.norm(points - tip, axis=1).min() for tip in tips])
        if not (clearance <= nearest + 1e-9).all():  # the tool point is on the arm
            raise AssertionError(f"{scene}: clearance above the tool point's distance")


SINGLE = 2000  # configurations checked one call each


def _before_single(checker: ck.CollisionChecker, row: np.ndarray) -> bool:
    """One configuration as free() checked it before the fast path and the spheres.

    Validation, a batch of one through the thread pool, the capsule-and-tree pruning.
    """
    flat, _ = checker._batch(row)
    return bool(checker._free(flat, checker.margin, PRUNE_CAPSULES)[0])


class CollisionFreeSpheres:
    """free() with the sphere models against the checker before them, in the same run."""

    params = ["panda", "row"]
    param_names = ["scene"]

    def setup(self, scene: str) -> None:
        self.checker = _checker(scene)
        self.q = _configs(self.checker.arm, BATCH, 0)
        self.rows = list(self.q[:SINGLE])
        free = self.checker.free(self.q)
        self.x = self.q[int(np.argmax(free))]  # a free configuration: every pair tested
        self.repeated = np.repeat(self.x[None], BATCH, axis=0)

    def time_free_batch(self, scene: str) -> None:
        self.checker.free(self.q)

    def time_free_single(self, scene: str) -> None:
        for row in self.rows:
            self.checker.free(row)

    def track_batch_checks_per_second(self, scene: str) -> float:
        return BATCH / median_seconds(lambda: self.checker.free(self.q))

    track_batch_checks_per_second.unit = "checks/s"  # type: ignore[attr-defined]

    def track_batch_checks_per_second_before(self, scene: str) -> float:
        checker = self.checker
        return BATCH / median_seconds(lambda: checker._free(self.q, checker.margin, PRUNE_CAPSULES))

    track_batch_checks_per_second_before.unit = "checks/s"  # type: ignore[attr-defined]

    def track_single_checks_per_second(self, scene: str) -> float:
        free = self.checker.free
        return SINGLE / median_seconds(lambda: [free(row) for row in self.rows], repeat=3)

    track_single_checks_per_second.unit = "checks/s"  # type: ignore[attr-defined]

    def track_single_checks_per_second_before(self, scene: str) -> float:
        checker = self.checker
        return SINGLE / median_seconds(
            lambda: [_before_single(checker, row) for row in self.rows], repeat=3
        )

    track_single_checks_per_second_before.unit = "checks/s"  # type: ignore[attr-defined]

    def track_single_fixed_cost_us(self, scene: str) -> float:
        """A one-configuration call less its check (the same row in a batch) [us], CPU time.

        Both on one thread, in CPU time (steadier than wall time on a loaded machine).
        """
        free, x = self.checker.free, self.x
        single = _one_thread_cpu_seconds(lambda: [free(x) for _ in range(SINGLE)]) / SINGLE
        check = _one_thread_cpu_seconds(lambda: free(self.repeated)) / BATCH
        return 1e6 * (single - check)

    track_single_fixed_cost_us.unit = "us"  # type: ignore[attr-defined]

    def track_single_fixed_cost_us_before(self, scene: str) -> float:
        checker, x = self.checker, self.x
        single = (
            _one_thread_cpu_seconds(lambda: [_before_single(checker, x) for _ in range(SINGLE)])
            / SINGLE
        )
        check = (
            _one_thread_cpu_seconds(
                lambda: checker._free(self.repeated, checker.margin, PRUNE_CAPSULES)
            )
            / BATCH
        )
        return 1e6 * (single - check)

    track_single_fixed_cost_us_before.unit = "us"  # type: ignore[attr-defined]

    def teardown(self, scene: str) -> None:
        checker = self.checker
        ours = np.array([bool(checker.free(row)) for row in self.rows])
        before = checker._free(self.q[:SINGLE], checker.margin, PRUNE_CAPSULES)
        if not (
            np.array_equal(ours, before) and np.array_equal(checker.free(self.q[:SINGLE]), ours)
        ):
            raise AssertionError(
                f"{scene}: the sphere-pruned free() disagrees with the checker before"
            )


EDGE = 32  # rows of an edge (straight joint-space line)
EDGES = 128


class CollisionFused:
    """The fused kernel against the path without it and a Python loop, one thread, CPU time."""

    params = ["panda", "row"]
    param_names = ["scene"]

    def setup(self, scene: str) -> None:
        self.checker = checker = _checker(scene)
        self.core = checker._core
        self.q = _configs(checker.arm, BATCH, 0)
        free = checker.free(self.q)
        self.free_rows = np.ascontiguousarray(self.q[free])
        ends = _configs(checker.arm, 2 * EDGES, 1).reshape(EDGES, 2, -1)
        t = np.linspace(0.0, 1.0, EDGE)[:, None]
        self.edges = [np.ascontiguousarray(a + t * (b - a)) for a, b in ends]
        self.loop_q = self.q[: BASELINE[scene]]
        self.reference = Oracle(checker)

    def _batch(self, prune: int) -> float:
        checker = self.checker
        return BATCH / _one_thread_cpu_seconds(lambda: checker._free(self.q, checker.margin, prune))

    def time_free_batch(self, scene: str) -> None:
        self.checker.free(self.q)

    def track_batch_checks_per_second(self, scene: str) -> float:
        return self._batch(PRUNE_SPHERES)

    track_batch_checks_per_second.unit = "checks/s"  # type: ignore[attr-defined]

    def track_batch_checks_per_second_unfused(self, scene: str) -> float:
        return self._batch(PRUNE_UNFUSED)

    track_batch_checks_per_second_unfused.unit = "checks/s"  # type: ignore[attr-defined]

    def track_batch_speedup_vs_pinocchio_loop(self, scene: str) -> float:
        loop = _one_thread_cpu_seconds(lambda: self.reference.free(self.loop_q), 3)
        return self._batch(PRUNE_SPHERES) * loop / len(self.loop_q)

    track_batch_speedup_vs_pinocchio_loop.unit = "x"  # type: ignore[attr-defined]

    def track_compiled_single_free_rows_per_second(self, scene: str) -> float:
        """Free rows one at a time on the calling thread (first_not_free), no Python per row."""
        core, rows, margin = self.core, self.free_rows, self.checker.margin
        empty = np.zeros(0)
        seconds = _one_thread_cpu_seconds(lambda: core.first_not_free(rows, margin, True, empty))
        return len(rows) / seconds

    track_compiled_single_free_rows_per_second.unit = "checks/s"  # type: ignore[attr-defined]

    def track_python_single_checks_per_second(self, scene: str) -> float:
        free = self.checker.free
        rows = list(self.q[:SINGLE])
        return SINGLE / _one_thread_cpu_seconds(lambda: [free(row) for row in rows], 3)

    track_python_single_checks_per_second.unit = "checks/s"  # type: ignore[attr-defined]

    def _python_single_us(self, verdict: int) -> float:
        """One ``free(q)`` call from Python [us], CPU time, on rows of one kernel verdict."""
        free = self.checker.free
        rows = list(self.q[self._verdicts() == verdict][:1000])
        if not rows:
            return float("nan")
        return 1e6 * _one_thread_cpu_seconds(lambda: [free(row) for row in rows], 5) / len(rows)

    def track_python_single_us_proven_free(self, scene: str) -> float:
        """``free(q)`` of one row the balls prove free (issue 33's target: <= 0.6 us)."""
        return self._python_single_us(col.FUSED_FREE)

    track_python_single_us_proven_free.unit = "us"  # type: ignore[attr-defined]

    def track_python_single_us_proven_colliding(self, scene: str) -> float:
        """``free(q)`` of one row the inner balls prove colliding."""
        return self._python_single_us(col.FUSED_HIT)

    track_python_single_us_proven_colliding.unit = "us"  # type: ignore[attr-defined]

    def track_python_single_us_open(self, scene: str) -> float:
        """``free(q)`` of one row the balls leave open (the exact path: coal)."""
        return self._python_single_us(col.FUSED_OPEN)

    track_python_single_us_open.unit = "us"  # type: ignore[attr-defined]

    def track_edge_rows_per_second(self, scene: str) -> float:
        """Edge rows per second of first_not_free (rows after the first collision skipped)."""
        core, margin = self.core, self.checker.margin
        empty = np.zeros(0)
        seconds = _one_thread_cpu_seconds(
            lambda: [core.first_not_free(e, margin, True, empty) for e in self.edges]
        )
        return EDGES * EDGE / seconds

    track_edge_rows_per_second.unit = "rows/s"  # type: ignore[attr-defined]

    def track_edge_rows_per_second_free_every_row(self, scene: str) -> float:
        checker = self.checker
        seconds = _one_thread_cpu_seconds(
            lambda: [checker._free(e, checker.margin, PRUNE_UNFUSED) for e in self.edges]
        )
        return EDGES * EDGE / seconds

    track_edge_rows_per_second_free_every_row.unit = "rows/s"  # type: ignore[attr-defined]

    def _verdicts(self) -> np.ndarray:
        out = np.empty(len(self.q), np.uint8)
        self.core.fused_verdicts(self.q, self.checker.margin, True, out)
        return out

    def _kernel_rows_per_second(self, q: np.ndarray) -> float:
        out = np.empty(len(q), np.uint8)
        core, margin = self.core, self.checker.margin
        return len(q) / _one_thread_cpu_seconds(lambda: core.fused_verdicts(q, margin, True, out))

    def track_rows_per_second_kernel_alone(self, scene: str) -> float:
        """The fused kernel alone (its verdicts, no exact path) on every row, blocks of 8."""
        return self._kernel_rows_per_second(self.q)

    track_rows_per_second_kernel_alone.unit = "rows/s"  # type: ignore[attr-defined]

    def track_rows_per_second_kernel_alone_proven_free(self, scene: str) -> float:
        """The kernel alone on the rows it proves free: what a free row costs it."""
        proven = np.ascontiguousarray(self.q[self._verdicts() == col.FUSED_FREE])
        return self._kernel_rows_per_second(proven)

    track_rows_per_second_kernel_alone_proven_free.unit = "rows/s"  # type: ignore[attr-defined]

    def track_rows_the_balls_decide_percent(self, scene: str) -> float:
        """Rows the fused kernel's balls alone decide, free or colliding (the rest: coal)."""
        return 100.0 * float((self._verdicts() != col.FUSED_OPEN).mean())

    track_rows_the_balls_decide_percent.unit = "%"  # type: ignore[attr-defined]

    def track_rows_the_balls_prove_free_percent(self, scene: str) -> float:
        return 100.0 * float((self._verdicts() == col.FUSED_FREE).mean())

    track_rows_the_balls_prove_free_percent.unit = "%"  # type: ignore[attr-defined]

    def track_rows_the_inner_balls_prove_colliding_percent(self, scene: str) -> float:
        return 100.0 * float((self._verdicts() == col.FUSED_HIT).mean())

    track_rows_the_inner_balls_prove_colliding_percent.unit = "%"  # type: ignore[attr-defined]

    def track_open_rows_per_second(self, scene: str) -> float:
        """The rows the balls leave open alone, through the exact path (coal's share)."""
        core, margin = self.core, self.checker.margin
        rows = np.ascontiguousarray(self.q[self._verdicts() == col.FUSED_OPEN])
        out = np.empty(len(rows), np.uint8)
        seconds = _one_thread_cpu_seconds(lambda: core.free(rows, margin, True, out, PRUNE_FUSED))
        return len(rows) / seconds

    track_open_rows_per_second.unit = "rows/s"  # type: ignore[attr-defined]

    def track_compiled_single_rows_per_second(self, scene: str) -> float:
        """Every row (free and colliding) one at a time on the calling thread, no Python."""
        core, margin = self.core, self.checker.margin
        rows = [np.ascontiguousarray(row[None]) for row in self.q[:SINGLE]]
        empty = np.zeros(0)
        seconds = _one_thread_cpu_seconds(
            lambda: [core.first_not_free(row, margin, True, empty) for row in rows], 3
        )
        return len(rows) / seconds

    track_compiled_single_rows_per_second.unit = "checks/s"  # type: ignore[attr-defined]

    def track_collision_free_percent(self, scene: str) -> float:
        return 100.0 * float(self.checker.free(self.q).mean())

    track_collision_free_percent.unit = "%"  # type: ignore[attr-defined]

    def teardown(self, scene: str) -> None:
        checker, core = self.checker, self.core
        fused = checker._free(self.q, checker.margin, PRUNE_SPHERES)
        if not np.array_equal(fused, checker._free(self.q, checker.margin, PRUNE_UNFUSED)):
            raise AssertionError(f"{scene}: the fused free() disagrees with the unfused path")
        if not np.array_equal(fused[: len(self.loop_q)], self.reference.free(self.loop_q)):
            raise AssertionError(f"{scene}: the fused free() disagrees with computeCollisions")
        for e in self.edges:
            row = checker._free(e, checker.margin, PRUNE_UNFUSED)
            first = int(np.argmin(row)) if not row.all() else len(row)
            if core.first_not_free(e, checker.margin, True, np.zeros(0)) != first:
                raise AssertionError(f"{scene}: first_not_free disagrees with free()")


class CollisionClearance:
    """Batched clearance() against a Python loop over pinocchio.computeDistances."""

    params = ["row", "row+1e3"]
    param_names = ["scene"]

    def setup(self, scene: str) -> None:
        self.arm = ck.CucumberArm()
        self.checker = ck.CollisionChecker(self.arm, _scene(scene))
        self.q = _configs(self.arm, BATCH, 1)
        self.loop_q = self.q[: {"row": 200, "row+1e3": 20}[scene]]
        self.reference = Oracle(self.checker)

    def time_clearance(self, scene: str) -> None:
        self.checker.clearance(self.q)

    def track_speedup_vs_pinocchio_loop(self, scene: str) -> float:
        ours = median_seconds(lambda: self.checker.clearance(self.q)) / BATCH
        loop = median_seconds(lambda: self.reference.clearance(self.loop_q), repeat=3)
        return loop / len(self.loop_q) / ours

    track_speedup_vs_pinocchio_loop.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, scene: str) -> None:
        ours = self.checker.clearance(self.loop_q)
        reference = self.reference.clearance(self.loop_q)
        positive = reference > 0
        if not np.allclose(ours[positive], reference[positive], rtol=0.0, atol=1e-6):
            raise AssertionError(f"{scene}: clearance() disagrees with computeDistances")


def problems(count: int = PROBLEMS) -> list[tuple[ck.CollisionChecker, np.ndarray, bool]]:
    """(checker, goal, straight line collides): home to 10 cm in front of a fruit.

    Plant rows of seeds 0, 1, ...; per row, the fruit whose pre-grasp is free, half
    of the problems with a colliding straight line, half with a free one.
    """
    arm = ck.CucumberArm()
    blocked: list[tuple[ck.CollisionChecker, np.ndarray, bool]] = []
    clear: list[tuple[ck.CollisionChecker, np.ndarray, bool]] = []
    seed = 0
    while (len(blocked) < count // 2 or len(clear) < count - count // 2) and seed < 200:
        row = ck.plant_row(plants=5, fruit_per_plant=3, seed=seed)
        checker = ck.CollisionChecker(arm, row.scene)
        for center in row.fruit_centers:
            goal = arm.ik(center - 0.1 * np.array([1.0, 0.0, 0.0])).q
            if not (np.isfinite(goal).all() and checker.free(goal)):
                continue
            collides = not checker.check_segment(HOME, goal).ok
            bucket, limit = (blocked, count // 2) if collides else (clear, count - count // 2)
            if len(bucket) < limit:
                bucket.append((checker, np.asarray(goal), collides))
        seed += 1
    return blocked + clear


UR5_HOME = np.array([0.0, -1.57, 0.0, -1.57, 0.0, 0.0])  # upright
UR5_PROBLEMS = 4


def ur5_problems(count: int = UR5_PROBLEMS) -> list[tuple[ck.CollisionChecker, np.ndarray, bool]]:
    """The UR5 with its meshes and the default gripper, from upright to 10 cm before a fruit.

    ``plant_row(row_distance=0.45, plants=7, fruit_per_plant=3, seed=0)``; the tool's
    z axis along +x (toward the fruit), the numerical IK from the home; the first
    ``count`` fruit whose pre-grasp is free.
    """
    checker = _checker("ur5+row")
    arm = checker.arm
    row = ck.plant_row(row_distance=0.45, plants=7, fruit_per_plant=3, seed=0)
    pose = np.eye(4)
    pose[:3, :3] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]
    out: list[tuple[ck.CollisionChecker, np.ndarray, bool]] = []
    for center in row.fruit_centers:
        pose[:3, 3] = center - (0.1, 0.0, 0.0)
        goal = np.asarray(arm.ik(pose, q_near=UR5_HOME).q)
        if np.isfinite(goal).all() and checker.free(goal) and len(out) < count:
            out.append((checker, goal, not checker.check_segment(UR5_HOME, goal).ok))
    return out


def dense_free(checker: ck.CollisionChecker, path: np.ndarray) -> bool:
    """Whether every configuration every 0.002 rad along the polyline is free."""
    for a, b in itertools.pairwise(path):
        steps = max(2, math.ceil(float(np.abs(b - a).max()) / DENSE) + 1)
        s = np.linspace(0.0, 1.0, steps)[:, None]
        if not checker.free(a + s * (b - a)).all():
            return False
    return True


def ompl_plan(
    checker: ck.CollisionChecker, start: np.ndarray, goal: np.ndarray, timeout: float, seed: int
) -> np.ndarray | None:
    """OMPL's RRTConnect with a Python validity checker (the same geometry), then simplified."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(seed + 1)
    arm = checker.arm
    n = arm.n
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
    # Motions checked every 0.002 rad (as a fraction of the space's extent).
    info.setStateValidityCheckingResolution(DENSE / space.getMaximumExtent())
    a, b = space.allocState(), space.allocState()
    for i in range(n):
        a[i], b[i] = float(start[i]), float(goal[i])
    setup.setStartAndGoalStates(a, b)
    setup.setPlanner(og.RRTConnect(info))
    solved = setup.solve(timeout)
    if not bool(solved) or not setup.haveExactSolutionPath():
        return None
    setup.simplifySolution(max(0.0, timeout - 0.0))
    path = setup.getSolutionPath()
    return np.array([[path.getState(k)[i] for i in range(n)] for k in range(path.getStateCount())])


def _has_ompl() -> bool:
    try:
        import ompl.geometric  # noqa: F401
    except ImportError:
        return False
    return True


PANDA_PROBLEMS = 12


def panda_scene() -> ck.Scene:
    """A table, a 7-box shelf, 6 vertical stems and 6 fruit before the Panda (its base at 0)."""
    scene = ck.Scene()
    scene.add_box((0.45, 0.0, -0.03), (1.3, 1.6, 0.04), name="table")
    x, depth, width, height = 0.62, 0.3, 0.8, 0.9
    scene.add_box((x + depth / 2, -width / 2, height / 2), (depth, 0.02, height), name="left")
    scene.add_box((x + depth / 2, width / 2, height / 2), (depth, 0.02, height), name="right")
    scene.add_box((x + depth, 0.0, height / 2), (0.02, width, height), name="back")
    for k, z in enumerate((0.1, 0.4, 0.65, height)):
        scene.add_box((x + depth / 2, 0.0, z), (depth, width, 0.02), name=f"board{k}")
    for k in range(6):
        y = -0.55 + 0.22 * k
        scene.add_capsule((0.4, y, 0.0), (0.4, y, 0.8), 0.01, name=f"stem{k}")
        scene.add_sphere((x + 0.12, -0.3 + 0.12 * k, 0.5 + 0.05 * (k % 2)), 0.03, name=f"fruit{k}")
    return scene


def panda_problems(
    count: int = PANDA_PROBLEMS,
) -> list[tuple[ck.CollisionChecker, np.ndarray, np.ndarray, bool]]:
    """(checker, start, goal, straight line collides) on the example-robot-data Panda.

    Its meshes, its SRDF and its mimic finger, among :func:`panda_scene`; seeded free
    start/goal pairs, three quarters of them with a colliding straight line.
    """
    urdf = _urdf_path("panda")
    arm = ck.Arm.from_urdf(urdf, "panda_hand")
    checker = ck.CollisionChecker(
        arm,
        panda_scene(),
        package_dirs=[urdf.parents[4]],
        srdf=urdf.parents[1] / "srdf" / "panda.srdf",
    )
    rng = np.random.default_rng(0)
    q = rng.uniform(arm.lower, arm.upper, (40 * count, arm.n))
    free = q[checker.free(q)]
    blocked_count = 3 * count // 4
    blocked: list[tuple[ck.CollisionChecker, np.ndarray, np.ndarray, bool]] = []
    clear: list[tuple[ck.CollisionChecker, np.ndarray, np.ndarray, bool]] = []
    for k in range(0, free.shape[0] - 1, 2):
        a, b = free[k], free[k + 1]
        collides = not checker.check_segment(a, b).ok
        bucket, limit = (blocked, blocked_count) if collides else (clear, count - blocked_count)
        if len(bucket) < limit:
            bucket.append((checker, a, b, collides))
        if len(blocked) + len(clear) == count:
            break
    return blocked + clear


PLANNERS = ("ours", "python", "ompl")


class Planning:
    """plan_path against its Python predecessor and OMPL's RRTConnect, in the same run.

    ``blocked`` and ``all``: the cucumber arm from its home to 10 cm before a fruit of a
    plant row (:func:`problems`); ``ur5``: the UR5 with its meshes and the default gripper
    (:func:`ur5_problems`); ``panda``: the example-robot-data Panda among a shelf and a
    table (:func:`panda_problems`). Per planner: success (a path that passes the dense
    check), median and 90th percentile time, and paths returned that fail the dense check.
    """

    params = ["blocked", "all", "ur5", "panda"]
    param_names = ["problems"]

    def setup(self, which: str) -> None:
        self.problems: list[tuple[ck.CollisionChecker, np.ndarray, np.ndarray, bool]]
        if which == "panda":
            self.problems = panda_problems()
        elif which == "ur5":
            self.problems = [(c, UR5_HOME, g, b) for c, g, b in ur5_problems()]
        else:
            every = problems()
            chosen = [p for p in every if p[2]] if which == "blocked" else every
            self.problems = [(c, HOME, g, b) for c, g, b in chosen]
        self.results: dict[str, tuple[float, float, float, int]] = {}

    def _run(self, planner: str) -> tuple[float, float, float, int]:
        """(success [%], median [s], 90th percentile [s], returned paths that collide)."""
        from cukekin.collision._planner_py import plan_path_python

        successes, colliding, seconds = 0, 0, []
        for k, (checker, start, goal, _) in enumerate(self.problems):
            begin = time.perf_counter()
            path: np.ndarray | None
            if planner == "ompl":
                path = ompl_plan(checker, start, goal, PLAN_TIMEOUT, k)
            else:
                plan = ck.plan_path if planner == "ours" else plan_path_python
                try:
                    path = plan(checker, start, goal, timeout=PLAN_TIMEOUT, seed=k)
                except ck.PlanningFailed:
                    path = None
            seconds.append(time.perf_counter() - begin)
            if path is not None:
                if dense_free(checker, path):
                    successes += 1
                else:
                    colliding += 1
        return (
            100.0 * successes / len(self.problems),
            float(np.median(seconds)),
            float(np.percentile(seconds, 90)),
            colliding,
        )

    def _measure(self, planner: str) -> tuple[float, float, float, int]:
        if planner not in self.results:
            if planner == "ompl" and not _has_ompl():
                self.results[planner] = (math.nan, math.nan, math.nan, 0)
            else:
                self.results[planner] = self._run(planner)
        return self.results[planner]

    def track_success_percent(self, which: str) -> float:
        return self._measure("ours")[0]

    track_success_percent.unit = "%"  # type: ignore[attr-defined]

    def track_median_seconds(self, which: str) -> float:
        return self._measure("ours")[1]

    track_median_seconds.unit = "s"  # type: ignore[attr-defined]

    def track_p90_seconds(self, which: str) -> float:
        return self._measure("ours")[2]

    track_p90_seconds.unit = "s"  # type: ignore[attr-defined]

    def track_colliding_paths(self, which: str) -> float:
        return float(self._measure("ours")[3])

    track_colliding_paths.unit = "paths"  # type: ignore[attr-defined]

    def track_python_success_percent(self, which: str) -> float:
        return self._measure("python")[0]

    track_python_success_percent.unit = "%"  # type: ignore[attr-defined]

    def track_python_median_seconds(self, which: str) -> float:
        return self._measure("python")[1]

    track_python_median_seconds.unit = "s"  # type: ignore[attr-defined]

    def track_python_p90_seconds(self, which: str) -> float:
        return self._measure("python")[2]

    track_python_p90_seconds.unit = "s"  # type: ignore[attr-defined]

    def track_ompl_success_percent(self, which: str) -> float:
        return self._measure("ompl")[0]

    track_ompl_success_percent.unit = "%"  # type: ignore[attr-defined]

    def track_ompl_median_seconds(self, which: str) -> float:
        return self._measure("ompl")[1]

    track_ompl_median_seconds.unit = "s"  # type: ignore[attr-defined]

    def track_time_ratio_vs_python(self, which: str) -> float:
        return self._measure("ours")[1] / self._measure("python")[1]

    track_time_ratio_vs_python.unit = "x"  # type: ignore[attr-defined]

    def track_time_ratio_vs_ompl(self, which: str) -> float:
        return self._measure("ours")[1] / self._measure("ompl")[1]

    track_time_ratio_vs_ompl.unit = "x"  # type: ignore[attr-defined]
