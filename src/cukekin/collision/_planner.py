"""plan_path: collision-free joint paths by RRT-Connect and shortcuts, in one compiled call.

The planner runs in the core (``src/core/plan/``) without the GIL: the
straight segment, four vias (the ends' middle with the first joint moved up and
down), then two trees grown by steps toward random samples and toward each other
(lazily by default: a growth checks some of its nodes, and a path found through
the trees is proven by the greedy pass, the tree segments it skips never
proven; else every step proven free before the next is tried, and the greedy
pass follows), random shortcuts (the greedy pass again if they joined any) and
a final verification of every segment not proven as one motion. A
motion is proven free by the sweep bound of :mod:`._bound` (no point of a
pair's shapes approaches the other by more than ``W_p @ |dq|``): it is cut
into pieces of at most 8 cm of sweep, each checked at its middle with the
margin plus half its sweep per pair (the checker's
``free_extra``), the pieces in bit-reversed order (the middle first), so that a
collision is met early and ends the check. A piece that fails is checked at
the margin itself (a collision: the motion is refused) and otherwise cut in
halves: down to 1/16384 of it within 4 of its own widths of an end of the
motion (a tight end), down to 1/4 of it elsewhere (a motion beside an
obstacle closer than a quarter of the slack is refused there). The final
verification re-proves each tree segment by the pieces its growth proved it
with. A seed gives the same path whenever the call finishes within ``timeout``.
"""

from __future__ import annotations

import math
import time
from typing import Any, TypeGuard

import numpy as np

from .._core.plan import plan_path as _core_plan
from .._errors import InvalidArgumentError, PlanningFailed, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_int, describe, frozen
from ..model import Arm
from ._checker import CollisionChecker

__all__ = ["PlannedPath", "plan_path"]

_WRAP = math.pi  # sampling range of a joint without limits: [-pi, pi]
_MAX_JOINT = 1e6  # [rad or m] the largest joint value planned from or to
_SEED_LIMIT = 2**64  # the core's seed is a 64-bit word
_MAX_VALUES = 2**23  # the core's trees' coordinates at most (rrt_connect.cpp's kMaxValues)
_STATUS_NO_PATH, _STATUS_CANCELLED, _STATUS_UNVERIFIED = 1, 2, 3
_STATUS_COLLIDES = {4: "q_start", 5: "q_goal"}
_STATUS_OUTSIDE = 6  # an end outside the limits, non-finite or beyond +-1e6 (the core checks)


def plan_path(
    checker: CollisionChecker,
    q_start: ArrayLike,
    q_goal: ArrayLike,
    *,
    timeout: float = 1.0,
    seed: int = 0,
    step: float = 0.05,
    shortcuts: int = 50,
    lazy: bool = True,
) -> PlannedPath:
    """A collision-free joint path from ``q_start`` to ``q_goal``.

    The straight segment first, then four vias (the ends' middle with the
    first joint moved by 1/6 and 2/6 of its range, up and down: a path of
    3 waypoints when both legs are proven free), then
    RRT-Connect in joint space within the arm's limits (joints without
    limits, or with limits beyond +-1e6, sampled in [-pi, pi], or over one
    turn from their one limit): two trees grown by steps of at most
    ``step`` rad, one up to 40 steps toward a random sample, the other then
    up to 4096 steps toward the first one's new node (lazily by default:
    see ``lazy``); then a greedy pass
    that joins every waypoint to the farthest one it sees, ``shortcuts``
    random shortcuts on what it left (and the greedy pass again if they
    joined any), and a verification of every segment. All of it runs in
    the compiled core,
    on the threads that :func:`cukekin.set_num_threads` allows (for
    motions of 256 pieces or more; the search itself is sequential, so
    that a seed gives one path).

    Every segment of the result is proven free on the exact geometry by
    the checker's sweep bounds (:meth:`CollisionChecker.motion_weights`):
    pieces of at most 8 cm of sweep checked with the margin plus half their
    own sweep, halved where a piece is not proven: down to 1/16384 of it
    near an end of the motion (about 2.4 um of room; in an eager growth, only
    near ``q_start`` or ``q_goal``), to 1/4 of it elsewhere
    (see the module); a narrower passage is given up, and an end within
    10 um of the margin cannot be left (GJK's slack).

    Args:
        checker: The collision checker (arm, scene, margin, self-collision).
        q_start: Start configuration [rad], shape ``(n,)``, inside the limits.
        q_goal: Goal configuration [rad], shape ``(n,)``, inside the limits.
        timeout: Planning time limit [s] > 0.
        seed: Seed of the random samples, 0 <= seed < 2**64 (the same seed,
            the same path, when the call finishes within ``timeout``).
        step: Largest joint-space step [rad] > 0 between tree nodes (L2).
        shortcuts: Random shortcut attempts, 0 <= shortcuts < 2**63.
        lazy: Lazy trees (the default): a growth (from ``q_start`` and
            ``q_goal`` too) checks every 8th node (and its last) at the
            margin instead of proving its steps, and a path through the trees
            is proven once it is found by the greedy pass: shortcuts proven as
            motions, the tree segments they leave each proven as one motion,
            those they skip never. When a tree segment fails, its tree is cut
            there; after 3 failures the nodes on no proven motion leave both
            trees and the search goes on as with ``lazy=False``, every step
            proven as it is added. The guarantee is the same either way; lazy
            trees ask about half the checks for the median Panda plan
            (docs/performance.md).

    Returns:
        Waypoints [rad], shape ``(K, n)``, K >= 2, first row ``q_start`` and
        last row ``q_goal`` (read-only): a :class:`PlannedPath`, with its
        statistics (time to the first path, iterations, checks, time in
        shortcutting). Every phase (the straight segment, the trees, the
        shortcuts and the verification) stops at ``timeout``: the call
        returns within it, give or take one configuration's check. A path
        found but not re-verified before the deadline is returned too (its
        segments were proven as they were added): ``verified`` says which.

    Raises:
        PlanningFailed: ``q_start`` or ``q_goal`` collides (its ``pair`` and
            ``argument`` say which shapes and which end), or no path was found
            within ``timeout`` (or before the trees held 2**23 coordinates, 64 MiB,
            about 200 MiB with their links, their lines' ends and spare room: steps of nanoradians)
            (its ``pair``: the pair nearest most often where
            the trees' steps were refused; the message says that neither end
            collides).
        JointLimitError: ``q_start`` or ``q_goal`` is outside the limits.
        InvalidArgumentError: a bad checker (or one whose arm has a continuous,
            spherical or free-flyer joint: ``(cos, sin)`` or quaternion coordinates),
            timeout, seed, step or shortcuts.
        KeyboardInterrupt: Ctrl-C (the core stops within about 10 ms).
    """
    started = time.perf_counter()
    if not isinstance(checker, CollisionChecker):
        raise InvalidArgumentError("checker", "a CollisionChecker", describe(checker))
    arm = checker.arm
    if arm.unit_spans:  # (cos, sin) or quaternion coordinates: samples and lines leave the circle
        _, _, joint = arm.unit_spans[0]
        raise InvalidArgumentError(
            "checker",
            "an arm of revolute and prismatic joints (plan_path samples and interpolates q "
            "linearly)",
            f"its arm's unit-vector joint {joint!r}",
        )
    n = arm.n
    if _plain(q_start, n) and _plain(q_goal, n):  # the core checks them against the limits
        start, goal = q_start, q_goal
    else:  # the full checks, which name the argument at fault
        start, goal = _checked_ends(arm, q_start, q_goal)
    if not (type(timeout) is float and 0.0 < timeout < math.inf):
        timeout = as_float(timeout, "timeout", positive=True, unit="s")
    if not (type(seed) is int and 0 <= seed < _SEED_LIMIT):
        seed = as_int(seed, "seed", minimum=0, maximum=_SEED_LIMIT - 1)
    if not (type(step) is float and 0.0 < step < math.inf):
        step = as_float(step, "step", positive=True, unit="rad")
    if not (type(shortcuts) is int and 0 <= shortcuts < 2**63):
        shortcuts = as_int(shortcuts, "shortcuts", minimum=0, maximum=2**63 - 1)
    if type(lazy) is not bool:
        if not isinstance(lazy, np.bool_):  # 1, "yes", None: a mistake, not a flag
            raise InvalidArgumentError("lazy", "True or False", describe(lazy))
        lazy = bool(lazy)
    # The search stops a little before the deadline, to name the pair that blocked it.
    reserve = min(0.1 * timeout, 0.25)
    arrays = _arrays(checker)
    for _ in range(2):
        spent = time.perf_counter() - started
        status, path, refused, stats = _core_plan(
            checker._core,
            start,
            goal,
            *arrays,
            checker.margin,
            checker.self_collision,
            seed,
            step,
            shortcuts,
            max(0.0, timeout - reserve - spent),
            max(0.0, timeout - spent),
            lazy,
        )
        if status != _STATUS_OUTSIDE:
            break
        # An end outside the limits, non-finite or beyond +-1e6: the full checks raise.
        start, goal = _checked_ends(arm, q_start, q_goal)
    else:  # never expected: the full checks passed ends that the core refused
        raise InvalidArgumentError(
            "q_start", f"joint values inside the limits and within +-{_MAX_JOINT:g}", "others"
        )
    if status in _STATUS_COLLIDES:
        name = _STATUS_COLLIDES[status]
        distance, pair = checker.nearest(np.array(start if name == "q_start" else goal))
        raise PlanningFailed(
            f"{name} is in collision (clearance {distance:.4g} m, margin {checker.margin:g} m)",
            pair,
            argument=name,
        )
    if status == _STATUS_CANCELLED:  # Ctrl-C raised in the core; another signal's handler did not
        raise KeyboardInterrupt
    if status == _STATUS_UNVERIFIED:
        raise PlanningFailed(
            "the path found failed its final verification (a defect of the planner: please "
            "report it with the problem)",
            None,
        )
    if status == _STATUS_NO_PATH:
        # The report's clearances cost milliseconds on meshes: the blocking pair's newest
        # one always, the rest only where their measured cost ends before the deadline.
        deadline = started + timeout
        free_ends = "neither q_start nor q_goal is in collision"
        blocking, share, per_row = _blocking_pair(checker, refused, deadline)
        ends = np.array([start, goal], dtype=np.float64)
        free_ends += _end_clearances(checker, ends, deadline, per_row)
        # The core stops at 2**23 coordinates of nodes well before a long timeout.
        full = stats[6] * arm.n > _MAX_VALUES
        why = (
            f"before the trees filled their {_MAX_VALUES} coordinates (steps of {step:g} rad) "
            if full
            else f"within the timeout of {timeout:g} s "
        )
        raise PlanningFailed(
            f"no path found {why}({stats[4]} iterations, "
            f"{stats[6]} nodes); {free_ends}{share}; raise {'step' if full else 'timeout'}, "
            "or lower the margin or move the obstacles",
            blocking,
        )
    return _result(path, started, stats, spent)


def _plain(q: object, n: int) -> TypeGuard[FloatArray]:
    """Whether ``q`` is a plain end: a float64 ndarray of shape ``(n,)``, C-contiguous.

    Its values (inside the limits, within +-1e6) are the core's to check, in a pass
    over a copy of its own (``_core.plan.plan_path``: status 6 when they are not).
    Anything else goes to :func:`_checked_ends`, whose errors name the argument.
    """
    return (
        type(q) is np.ndarray and q.dtype == np.float64 and q.shape == (n,) and q.flags.c_contiguous
    )


def _checked_ends(arm: Arm, q_start: object, q_goal: object) -> FloatArray:
    """The ends as a ``(2, n)`` array, every check with the argument's name in its error."""
    start = arm.require_within_limits(q_start, "q_start")
    goal = arm.require_within_limits(q_goal, "q_goal")
    for name, value in (("q_start", start), ("q_goal", goal)):
        if value.shape != (arm.n,):
            raise ShapeError(name, f"shape ({arm.n},)", f"shape {value.shape}")
    ends = np.empty((2, arm.n))
    ends[0], ends[1] = start, goal
    for k, name in enumerate(("q_start", "q_goal")):
        if not np.abs(ends[k]).max() <= _MAX_JOINT:  # a unit mistake: steps stay finite
            raise InvalidArgumentError(name, f"joint values within +-{_MAX_JOINT:g}", "larger ones")
    return ends


_Arrays = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]


def _arrays(checker: CollisionChecker) -> _Arrays:
    """The core's arrays of a checker's problem (kept on it: they cost more than a plan).

    (limit_lower, limit_upper, lower, upper, weights): the joint limits the ends are
    checked against, the sampling box and the sweep bounds (the checker expands mimic
    joints itself).
    """
    arrays: _Arrays | None = checker._plan_arrays
    if arrays is None:
        arm = checker.arm
        lower, upper = _box(arm.lower, arm.upper)
        limits = (
            np.ascontiguousarray(arm.lower, dtype=np.float64),
            np.ascontiguousarray(arm.upper, dtype=np.float64),
        )
        arrays = (*limits, lower, upper, _weights(checker))
        checker._plan_arrays = arrays
    return arrays


def _box(lower: FloatArray, upper: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The sampling box of limits ``lower``, ``upper`` (n,), inside them.

    A limit beyond +-1e6 is none (Pinocchio's +-DBL_MAX of a joint without limits: its
    width would overflow to inf and every sample be NaN): a joint without limits is sampled
    in [-pi, pi], one with a single limit over one turn (2 pi) from it.
    """
    low = np.where(np.abs(lower) <= _MAX_JOINT, lower, np.nan)
    high = np.where(np.abs(upper) <= _MAX_JOINT, upper, np.nan)
    none = np.isnan(low) & np.isnan(high)
    low, high = np.where(none, -_WRAP, low), np.where(none, _WRAP, high)
    low = np.where(np.isnan(low), high - 2 * _WRAP, low)
    high = np.where(np.isnan(high), low + 2 * _WRAP, high)
    return np.ascontiguousarray(low, dtype=np.float64), np.ascontiguousarray(high, dtype=np.float64)


def _weights(checker: CollisionChecker) -> FloatArray:
    """The sweep bounds per pair, shape ``(S + P, n)``: shapes' rows, then self pairs'."""
    shapes = checker.motion_weights()
    pairs = checker._pair_weights()
    if not checker.self_collision:  # the self pairs are not checked: they set no piece count
        pairs = np.zeros_like(pairs)
    return np.ascontiguousarray(np.vstack([shapes, pairs]), dtype=np.float64)


def _end_clearances(
    checker: CollisionChecker, ends: FloatArray, deadline: float, per_row: float
) -> str:
    """The report's words on the ends' clearances, those whose cost ends before the deadline.

    ``per_row``: the measured seconds of one clearance (0.0: none measured yet, then the
    start's is measured alone first, if there is time at all).
    """
    now = time.perf_counter()
    if per_row > 0.0 and now + 2 * per_row < deadline:
        both = checker._clearance(ends)[0]
        return f" (clearances {both[0]:.4g} m and {both[1]:.4g} m)"
    if per_row > 0.0 or now >= deadline:
        return ""
    start = float(checker._clearance(ends[:1])[0][0])
    cost = time.perf_counter() - now
    if time.perf_counter() + cost >= deadline:
        return f" (clearance of q_start {start:.4g} m)"
    goal = float(checker._clearance(ends[1:])[0][0])
    return f" (clearances {start:.4g} m and {goal:.4g} m)"


def _blocking_pair(
    checker: CollisionChecker, refused: FloatArray, deadline: float
) -> tuple[tuple[str, str] | None, str, float]:
    """The pair nearest most often where steps were refused, checked until the deadline.

    Returns:
        The pair (None: none), the report's words on it, and the measured seconds of one
        configuration's clearance (0.0: none measured).
    """
    counts: dict[tuple[str, str], int] = {}
    seen = 0
    samples = refused[::-1]
    lo = 0
    per_row = 0.0  # [s] one clearance, measured on the first
    while lo < len(samples):  # newest first, up to 8 clearances a batch
        # The newest always, alone (a loaded machine may reach the report's deadline
        # before it, and the report would then name no pair); then batches whose measured
        # cost ends before the deadline: a mesh's clearance costs milliseconds, a batch of
        # 8 begun just before the deadline ran 50 ms past it on the UR5.
        now = time.perf_counter()
        size = 1 if lo == 0 else min(8, int((deadline - now) / per_row) if per_row > 0 else 8)
        if size <= 0 or (lo and now > deadline):
            break
        began = time.perf_counter()
        _, arm, other = checker._clearance(np.ascontiguousarray(samples[lo : lo + size]))
        if lo == 0:
            per_row = time.perf_counter() - began
        lo += size
        for a, o in zip(arm.tolist(), other.tolist(), strict=True):
            pair = checker.pair_names(int(a), int(o))
            if pair != ("", ""):
                counts[pair] = counts.get(pair, 0) + 1
                seen += 1
    if not counts:
        return None, "", per_row
    pair = max(counts, key=lambda key: counts[key])
    return (
        pair,
        f"; the pair nearest where the trees' steps were refused, in {counts[pair]} of "
        f"{seen} such configurations",
        per_row,
    )


class PlannedPath(np.ndarray[Any, np.dtype[np.float64]]):
    """The waypoints [rad] of :func:`plan_path`, shape ``(K, n)`` (read-only), and its statistics.

    An ``ndarray`` in every other way (a slice or a view keeps the attributes).

    Attributes:
        time_to_first_solution: Seconds from the call to the first path found
            (the straight segment, or the trees' connection), before shortcuts.
        planning_time: Seconds from the call to the return.
        iterations: Vias tried and RRT-Connect iterations (0: the straight
            segment was free).
        checks: Configurations the checker was asked about (every piece of
            every motion tried, its refinements included; on more than one thread
            it may vary from run to run by the pieces checked past a failure).
        nodes: Nodes of the two trees (0: the straight segment was free; 3:
            the path through a via, before any tree).
        shortcut_time: Seconds spent shortcutting (random shortcuts and the
            greedy pass; with lazy trees the greedy pass proves the first path,
            and its time is in ``time_to_first_solution`` too).
        verified: Whether every segment that was not proven as one motion (a
            tree's chain of steps) was proven free once more, as it is returned,
            before the deadline (each was proven as it was added).
    """

    time_to_first_solution: float
    planning_time: float
    iterations: int
    checks: int
    nodes: int
    shortcut_time: float
    verified: bool

    def __reduce__(self) -> tuple[Any, ...]:
        # ndarray's own pickle drops the attributes: rebuild through _rebuild_path.
        return (_rebuild_path, (np.array(self), self._fields()))

    def _fields(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in _FIELDS}

    def __array_finalize__(self, obj: Any) -> None:
        # A view of a plain array gets the defaults; a view of a path, its statistics.
        fields = getattr(obj, "__dict__", None) if isinstance(obj, PlannedPath) else None
        if fields is None:
            self.__dict__.update(_DEFAULTS)
        else:
            self.__dict__.update({name: fields.get(name, _DEFAULTS[name]) for name in _FIELDS})


_FIELDS: dict[str, tuple[Any, Any]] = {
    "time_to_first_solution": (float, math.nan),
    "planning_time": (float, math.nan),
    "iterations": (int, 0),
    "checks": (int, 0),
    "nodes": (int, 0),
    "shortcut_time": (float, 0.0),
    "verified": (bool, False),
}
_DEFAULTS = {name: default for name, (_, default) in _FIELDS.items()}


def _result(path: FloatArray, started: float, stats: Any, spent: float) -> PlannedPath:
    """A :class:`PlannedPath` of the core's path and statistics (``spent``: seconds before it)."""
    first, _, shortcut_seconds, _, iterations, checks, nodes, verified = stats
    # A copy that owns its data (K x n, a microsecond): numpy lets any view of the core's
    # array (whose owner is a writable buffer, not an ndarray) be made writeable again.
    out = frozen(np.array(path, dtype=np.float64)).view(PlannedPath)
    # The core's tuple holds Python floats, ints and a bool already: no conversions.
    out.__dict__.update(
        time_to_first_solution=spent + first,
        iterations=iterations,
        checks=checks,
        nodes=nodes,
        shortcut_time=shortcut_seconds,
        verified=verified,
        planning_time=time.perf_counter() - started,
    )
    return out


def _rebuild_path(q: FloatArray, *fields: Any) -> PlannedPath:
    """Unpickle a :class:`PlannedPath` (read-only, its statistics kept).

    ``fields``: a dict of the attributes, or (an older pickle) the time to the first
    solution, the planning time and the iterations.
    """
    out = frozen(np.array(q, dtype=np.float64)).view(PlannedPath)
    values = fields[0] if len(fields) == 1 and isinstance(fields[0], dict) else {}
    if not values:
        names = ("time_to_first_solution", "planning_time", "iterations")
        values = dict(zip(names, fields, strict=False))
    for name, value in values.items():
        if name in _FIELDS:
            setattr(out, name, _FIELDS[name][0](value))
    return out
