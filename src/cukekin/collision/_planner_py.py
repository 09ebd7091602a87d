"""The Python planner that the compiled one replaced, kept for the benchmarks only.

:func:`plan_path_python` is :func:`cukekin.plan_path` as it was before the planner
moved into the core (``src/core/plan/``): the same arguments and result, slower.
Nothing of the library calls it; ``benchmarks/bench_collision.py`` compares the two.

RRT-Connect on batched checks, then shortcuts.

Every tree node keeps its clearance, so an edge is proven free by one batched
clearance of its new end (``d(a) + d(b) > M``, the bound of :mod:`._path`),
and only edges that fail that test are split further. A connection step
computes all of its configurations toward the target in one batch. The random
numbers come from ``numpy.random.default_rng(seed)`` and the loop counts
iterations, so a seed gives the same path whenever the planner finishes
within ``timeout``.

With meshes on the arm, coal's distances cost far more than its yes/no
checks (a mesh's distance visits most of its bounding volumes, a collision
check stops at the first that is clear), so the planner proves its steps by
checks with a slack instead (:func:`._sweep.sweep_free`, 1 cm): no
clearances at all, a little room given up near the obstacles.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError, PlanningFailed, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_int, describe, frozen
from ._checker import CollisionChecker
from ._path import OutOfTime, check_samples
from ._planner import PlannedPath
from ._sweep import SLACK, quantized_slacks, step_bounds, sweep_free

__all__ = ["plan_path_python"]

_ENDS = np.array([0.0, 1.0])  # the sample times of one segment
_WRAP = math.pi  # sampling range of a joint without limits: [-pi, pi]
_REFINE = 2  # finer sweep tests of a step the slack leaves unproven (1/8, 1/64 of it)


class _Tree:
    """Nodes, their parents and clearances (minus the margin), grown in place."""

    def __init__(self, root: FloatArray, clearance: float) -> None:
        self.q = np.empty((1024, root.size))
        self.d = np.empty(1024)
        self.parent = np.empty(1024, dtype=np.int64)
        self.q[0], self.d[0], self.parent[0] = root, clearance, -1
        self.size = 1

    def add(self, q: FloatArray, d: FloatArray, parent: int) -> int:
        """Append a chain of nodes (each the child of the one before); return the last index."""
        count = q.shape[0]
        while self.size + count > self.q.shape[0]:
            grow = self.q.shape[0]
            self.q = np.concatenate([self.q, np.empty_like(self.q[:grow])])
            self.d = np.concatenate([self.d, np.empty(grow)])
            self.parent = np.concatenate([self.parent, np.empty(grow, dtype=np.int64)])
        lo = self.size
        self.q[lo : lo + count] = q
        self.d[lo : lo + count] = d
        self.parent[lo] = parent
        self.parent[lo + 1 : lo + count] = np.arange(lo, lo + count - 1)
        self.size += count
        return int(lo + count - 1)

    def nearest(self, q: FloatArray, scale: FloatArray) -> int:
        diff = (self.q[: self.size] - q) * scale
        squared: FloatArray = np.einsum("ij,ij->i", diff, diff)
        return int(np.argmin(squared))

    def branch(self, node: int) -> list[FloatArray]:
        out = []
        while node >= 0:
            out.append(self.q[node].copy())
            node = int(self.parent[node])
        return out


class _Planner:
    def __init__(self, checker: CollisionChecker, step: float, deadline: float) -> None:
        self.checker = checker
        self.step = step
        self.deadline = deadline
        self.margin = checker.margin
        self.sweep = checker._slow_clearance
        self.ends: list[tuple[FloatArray, float]] = []  # (start or goal, its slack)
        self.refused: list[FloatArray] = []  # where steps were not proven (the newest last)

    def clearance(self, q: FloatArray) -> FloatArray:
        """Clearance minus the margin [m] of each row; +-inf (free or not) in sweep mode."""
        if self.sweep:
            free = self.checker._free(np.ascontiguousarray(q), self.margin)
            return np.where(free, np.inf, -np.inf)
        d, _, _ = self.checker._clearance(np.ascontiguousarray(q))
        return d - self.margin

    def slacks(self, qa: FloatArray, qb: FloatArray) -> FloatArray:
        """The sweep test's slack [m] per step: less on a step from or to a tight end."""
        slack = np.full(qa.shape[0], SLACK)
        for end, room in self.ends:
            touches = (qa == end).all(axis=1) | (qb == end).all(axis=1)
            slack[touches] = np.minimum(slack[touches], room)
        return slack

    def steps_free(self, qa: FloatArray, qb: FloatArray) -> Any:
        """Whether each step ``qa[k] -> qb[k]`` is proven free (sweep mode, before the deadline)."""
        return sweep_free(self.checker, qa, qb, self.slacks(qa, qb), self.deadline)

    def chain_free(self, qa: FloatArray, qb: FloatArray) -> int:
        """How many of the consecutive steps ``qa[k] -> qb[k]`` are proven free, from the first.

        A step the slack does not prove is tried again with an eighth of it, then a
        64th (eight and 64 times the pieces): a pair that stays within a few
        millimetres (a gripper beside the wrist) passes on finer pieces. Only the
        first unproven step is refined at a time, and none after the deadline.
        """
        slack = self.slacks(qa, qb)
        free = sweep_free(self.checker, qa, qb, slack, self.deadline)
        k = 0
        while True:
            unproven = np.flatnonzero(~free[k:])
            if unproven.size == 0:
                return int(free.size)
            k += int(unproven[0])
            if time.perf_counter() > self.deadline:  # out of time: the steps proven so far
                return k
            finer = slack[k : k + 1]
            for _ in range(_REFINE):
                finer = finer / 8.0
                if sweep_free(self.checker, qa[k : k + 1], qb[k : k + 1], finer, self.deadline)[0]:
                    break
            else:
                return k
            k += 1

    def segment_free(self, a: FloatArray, b: FloatArray) -> bool:
        """Whether the straight segment from ``a`` to ``b`` is proven free (before the deadline)."""
        if self.sweep:
            return bool(self.steps_free(a[None], b[None])[0])
        try:
            report = check_samples(self.checker, np.stack([a, b]), _ENDS, self.deadline)
        except OutOfTime:
            return False
        return report.ok

    def note_refused(self, q: FloatArray) -> None:
        """Keep (the last 64 of) the configurations where a step was not proven free."""
        self.refused.append(q.copy())
        if len(self.refused) > 64:
            del self.refused[0]

    def blocking_pair(self) -> tuple[tuple[str, str] | None, str]:
        """The pair nearest most often where steps were refused, checked until the deadline."""
        counts: dict[tuple[str, str], int] = {}
        seen = 0
        samples = self.refused[::-1]
        for lo in range(0, len(samples), 8):  # newest first, 8 clearances a batch
            # The first batch always (microseconds): a loaded machine may reach the
            # report's deadline before it, and the report would then name no pair.
            if lo and time.perf_counter() > self.deadline:
                break
            _, arm, other = self.checker._clearance(np.ascontiguousarray(samples[lo : lo + 8]))
            for a, o in zip(arm.tolist(), other.tolist(), strict=True):
                pair = self.checker.pair_names(int(a), int(o))
                if pair != ("", ""):
                    counts[pair] = counts.get(pair, 0) + 1
                    seen += 1
        if not counts:
            return None, ""
        pair = max(counts, key=lambda key: counts[key])
        return pair, (
            f"; the pair nearest where the trees' steps were refused, in {counts[pair]} of "
            f"{seen} such configurations"
        )

    def edge_free(self, a: FloatArray, b: FloatArray, da: float, db: float) -> bool:
        if not (da > 0.0 and db > 0.0):
            return False
        if da + db > float(step_bounds(self.checker, (b - a)[None])[0]):
            return True
        return self.segment_free(a, b)

    def extend(
        self, tree: _Tree, target: FloatArray, scale: FloatArray, limit: float
    ) -> tuple[int, bool]:
        """Grow ``tree`` toward ``target`` by steps, at most ``limit`` rad; (last node, reached)."""
        near = tree.nearest(target, scale)
        start = tree.q[near]
        delta = target - start
        length = float(np.linalg.norm(delta))
        if length == 0.0:
            return near, True
        reach = min(length, limit)
        steps = max(1, math.ceil(reach / self.step))
        fractions = np.arange(1, steps + 1) * (reach / length / steps)
        points = start + fractions[:, None] * delta
        if reach == length:
            points[-1] = target  # exactly: the trees meet on one configuration
        if self.sweep:  # all the steps in one batch
            d = np.full(steps, np.inf)
            accepted = self.chain_free(np.vstack([start[None], points[:-1]]), points)
        else:
            d = self.clearance(points)
            accepted = 0
            previous, d_previous = start, float(tree.d[near])
            for k in range(steps):
                if not self.edge_free(previous, points[k], d_previous, float(d[k])):
                    break
                previous, d_previous = points[k], float(d[k])
                accepted += 1
        if accepted < steps:
            self.note_refused(points[accepted])
        if accepted == 0:
            return near, False
        last = tree.add(points[:accepted], d[:accepted], near)
        return last, accepted == steps and reach == length

    def shortcut(
        self, path: list[FloatArray], rng: np.random.Generator, attempts: int
    ) -> list[FloatArray]:
        for _ in range(attempts):
            if len(path) <= 2 or time.perf_counter() > self.deadline:
                break
            i, j = sorted(int(v) for v in rng.choice(len(path), size=2, replace=False))
            if j - i < 2:
                continue
            if self.segment_free(path[i], path[j]):
                path = path[: i + 1] + path[j:]
        # Then a greedy pass: from each waypoint, the farthest one it sees.
        out = [path[0]]
        i = 0
        while i < len(path) - 1:
            if time.perf_counter() > self.deadline:  # out of time: the rest as it is (free)
                return out + path[i + 1 :]
            j = len(path) - 1
            while j > i + 1 and not self.segment_free(path[i], path[j]):
                if time.perf_counter() > self.deadline:
                    return out + path[i + 1 :]
                j -= 1
            out.append(path[j])
            i = j
        return out


# A connect grows at most this many steps per iteration, so that one extension (its points
# in one batch) stays bounded in time and memory whatever ``step`` is.
_CONNECT_STEPS = 4096


def plan_path_python(
    checker: CollisionChecker,
    q_start: ArrayLike,
    q_goal: ArrayLike,
    *,
    timeout: float = 1.0,
    seed: int = 0,
    step: float = 0.05,
    shortcuts: int = 50,
) -> PlannedPath:
    """A collision-free joint path from ``q_start`` to ``q_goal``.

    RRT-Connect in joint space within the arm's limits (bidirectional trees
    grown by batched steps of ``step`` rad toward random samples and toward
    each other, a connection at most 4096 steps per iteration), then random
    shortcuts and a greedy pass that joins every waypoint to the farthest one
    it sees; both stop at the timeout, keeping the path found (free, less
    short). Every segment of the result is proven free by the checker's between-samples bound
    (:meth:`CollisionChecker.check_segment`; with meshes on the arm, by checks
    with a 1 cm slack at a resolution set by the shapes' sweep, which may give
    up passages narrower than that). The straight segment is tried
    first.

    Args:
        checker: The collision checker (arm, scene, margin, self-collision).
        q_start: Start configuration [rad], shape ``(n,)``, inside the limits.
        q_goal: Goal configuration [rad], shape ``(n,)``, inside the limits.
        timeout: Planning time limit [s] > 0.
        seed: Seed of the random samples (the same seed, the same path).
        step: Largest joint-space step [rad] > 0 between tree nodes (L2).
        shortcuts: Random shortcut attempts, >= 0.

    Returns:
        Waypoints [rad], shape ``(K, n)``, K >= 2, first row ``q_start`` and
        last row ``q_goal`` (read-only): a :class:`PlannedPath`, whose
        ``time_to_first_solution`` and ``planning_time`` say how long it took.
        Every phase (the straight segment, the trees, the shortcuts and the
        greedy pass) stops at ``timeout``: the call returns within it, give
        or take one batch of the core (a few milliseconds).

    Raises:
        PlanningFailed: ``q_start`` or ``q_goal`` collides (its ``pair`` and
            ``argument`` say which shapes and which end), or no path was found
            within ``timeout`` (its ``pair``: the pair nearest most often where
            the trees' steps were refused; the message says that neither end
            collides).
        JointLimitError: ``q_start`` or ``q_goal`` is outside the limits.
        InvalidArgumentError: a bad checker, timeout, seed or step.
    """
    started = time.perf_counter()
    if not isinstance(checker, CollisionChecker):
        raise InvalidArgumentError("checker", "a CollisionChecker", describe(checker))
    arm = checker.arm
    start = arm.require_within_limits(q_start, "q_start")
    goal = arm.require_within_limits(q_goal, "q_goal")
    for name, value in (("q_start", start), ("q_goal", goal)):
        if value.shape != (arm.n,):
            raise ShapeError(name, f"shape ({arm.n},)", f"shape {value.shape}")
    timeout = as_float(timeout, "timeout", positive=True, unit="s")
    seed = as_int(seed, "seed", minimum=0)
    step = as_float(step, "step", positive=True, unit="rad")
    shortcuts = as_int(shortcuts, "shortcuts", minimum=0)
    planner = _Planner(checker, step, started + timeout)
    ends = np.stack([start, goal])
    d_ends = planner.clearance(ends)
    for k, name in enumerate(("q_start", "q_goal")):
        if not d_ends[k] > 0.0:
            distance, pair = checker.nearest(ends[k])
            raise PlanningFailed(
                f"{name} is in collision (clearance {distance:.4g} m, margin {checker.margin:g} m)",
                pair,
                argument=name,
            )
    clear_ends = checker._clearance(ends)[0] if planner.sweep else d_ends + checker.margin
    if planner.sweep:  # the pieces next to an end must pass with the slack: 0.4 of its room
        rooms = quantized_slacks(0.4 * (clear_ends - checker.margin))
        planner.ends = [(start, float(rooms[0])), (goal, float(rooms[1]))]
    rng = np.random.default_rng(seed)
    if planner.segment_free(start, goal):
        return _result([start, goal], started, time.perf_counter(), 0)
    lower = np.where(np.isfinite(arm.lower), arm.lower, -_WRAP)
    upper = np.where(np.isfinite(arm.upper), arm.upper, _WRAP)
    scale = np.ones(arm.n)
    trees = (_Tree(start, float(d_ends[0])), _Tree(goal, float(d_ends[1])))
    limit = 8.0 * step
    iterations = 0
    # The search stops a little before the deadline, to name the pair that blocked it.
    reserve = min(0.1 * timeout, 0.25)
    while True:
        iterations += 1
        if time.perf_counter() > planner.deadline - reserve:
            blocking, share = planner.blocking_pair()
            raise PlanningFailed(
                f"no path found within the timeout of {timeout:g} s ({iterations} iterations, "
                f"{trees[0].size + trees[1].size} nodes); neither q_start nor q_goal is in "
                f"collision (clearances {clear_ends[0]:.4g} m and {clear_ends[1]:.4g} m)"
                f"{share}; raise timeout, or lower the margin or move the obstacles",
                blocking,
            )
        a, b = trees if iterations % 2 else trees[::-1]
        target = rng.uniform(lower, upper)
        node_a, _ = planner.extend(a, target, scale, limit)
        node_b, reached = planner.extend(b, a.q[node_a], scale, _CONNECT_STEPS * step)
        if reached:
            path_a, path_b = a.branch(node_a), b.branch(node_b)
            if a is trees[1]:
                path_a, path_b = path_b, path_a
            path = path_a[::-1] + path_b[1:]
            break
    found = time.perf_counter()
    path = planner.shortcut(path, rng, shortcuts)
    path[0], path[-1] = start, goal
    return _result(path, started, found, iterations)


def _result(path: list[FloatArray], started: float, found: float, iterations: int) -> PlannedPath:
    out = frozen(np.array(path, dtype=np.float64)).view(PlannedPath)
    out.time_to_first_solution = found - started
    out.planning_time = time.perf_counter() - started
    out.iterations = iterations
    return out
