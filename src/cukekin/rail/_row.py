"""Plan a row end to end: the table, the stops, the order; and the naive plan to compare with."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._errors import CukekinError, InvalidArgumentError
from .._typing import ArrayLike, BoolArray, FloatArray
from .._validate import as_float, describe
from ..model import Arm
from ._cover import SPEED, STOP_TIME, CoverMethod, CoverObjective, choose_stops
from ._grasp import TRANSIT_STEP, transit_samples
from ._mounted import segment_checkers
from ._plan import RowPlan, TransitCheck, build_plan
from ._rail import Rail
from ._reach import rate_limits, row_reach
from ._table import RowReach

__all__ = ["naive_plan", "plan_row"]


_COLLISION_OPTIONS = ("scene", "names", "margin", "end_effector", "package_dirs")


def _options(arm: Arm, table: RowReach) -> tuple[Any, ...]:
    """The moves' options the table's cycle times were estimated with."""
    if table.vmax is None or table.amax is None:
        v, a = rate_limits(arm, table.vmax, table.amax)
    else:
        v, a = table.vmax, table.amax
    return v, a, table.law, table.approach, table.dwell


def _transit(arm: Arm, rail: Rail, reach: dict[str, Any]) -> TransitCheck | None:
    """The straight joint moves between lines checked against ``reach``'s scene (or None)."""
    scene = reach.get("scene")
    if scene is None:
        return None
    checkers = segment_checkers(
        arm,
        rail,
        scene,
        margin=reach.get("margin", 0.0),
        end_effector=reach.get("end_effector"),
        package_dirs=reach.get("package_dirs"),
    )

    def free(s: float, qa: FloatArray, qb: FloatArray) -> BoolArray:
        seg = checkers[int(rail.segment(s))]
        q, owner = transit_samples(qa, qb, TRANSIT_STEP)
        ok = np.ones(qa.shape[0], dtype=bool)
        if owner.size:
            hit = ~seg.checker.free_touching(
                seg.q(np.full(owner.size, s), q), np.full(owner.size, -1)
            )
            ok[np.unique(owner[hit])] = False
        return ok

    return free


def _strict(plan: RowPlan, strict: bool) -> RowPlan:
    if strict and plan.unreachable:
        listed = "; ".join(f"fruit {i}: {why}" for i, why in list(plan.unreachable.items())[:10])
        more = len(plan.unreachable) - 10
        raise CukekinError(
            f"{len(plan.unreachable)} of {plan.fruit.shape[0]} fruit cannot be picked: {listed}"
            + (f"; and {more} more" if more > 0 else "")
        )
    return plan


def plan_row(
    arm: Arm,
    rail: Rail,
    fruit: ArrayLike,
    *,
    objective: CoverObjective = "time",
    method: CoverMethod = "auto",
    speed: float = SPEED,
    stop_time: float = STOP_TIME,
    table: RowReach | None = None,
    strict: bool = False,
    **reach: Any,
) -> RowPlan:
    """Plan a row's harvest: the stops (fewest, or least total time), each stop's order.

    Args:
        arm: The arm on the carriage.
        rail: The rail.
        fruit: Fruit positions [m], greenhouse frame, shape ``(N, 3)``.
        objective: ``"stops"`` (fewest stops) or ``"time"`` (least total time).
        method: ``"auto"``, ``"exact"`` or ``"greedy"`` (see :func:`choose_stops`).
        speed: The vehicle's speed [m/s] > 0.
        stop_time: The cost of one stop [s] >= 0.
        table: A :func:`row_reach` table of these fruit already made, or None.
        strict: Raise when a fruit cannot be picked (else the plan lists it
            in :attr:`RowPlan.unreachable` with its reason).
        **reach: The options of :func:`row_reach` (``scene``, ``names``,
            ``stops``, ``spacing``, ``directions``, ``approach``, ``law``, ...).

    Returns:
        A :class:`RowPlan`.

    Raises:
        InvalidArgumentError: bad input (an empty row, a bad option).
        CukekinError: no fruit reachable at all; with ``strict``, any fruit unreachable.
    """
    v = as_float(speed, "speed", positive=True, maximum=100.0, unit="m/s")
    t_stop = as_float(stop_time, "stop_time", nonnegative=True, maximum=1e6, unit="s")
    if table is None:
        table = row_reach(arm, rail, fruit, **reach)
    elif not isinstance(table, RowReach):
        raise InvalidArgumentError("table", "a RowReach or None", describe(table))
    elif table.fruit.shape != np.shape(fruit) or not np.array_equal(
        table.fruit, np.asarray(fruit, dtype=np.float64)
    ):
        raise InvalidArgumentError("table", "the table of these fruit", "another row's")
    else:
        for key in reach:
            if key not in _COLLISION_OPTIONS:
                raise InvalidArgumentError(
                    key, "given to row_reach, not with a table (the table has its own)", "both"
                )
    vmax, amax, law, approach, dwell = _options(arm, table)
    choice = choose_stops(table, objective=objective, method=method, stop_time=t_stop)
    transit = _transit(arm, rail, reach)

    def planned(chosen: Any) -> RowPlan:
        return build_plan(
            arm,
            rail,
            table,
            chosen.assignment,
            vmax=vmax,
            amax=amax,
            law=law,
            approach=approach,
            dwell=dwell,
            speed=v,
            stop_time=t_stop,
            method=chosen.method,
            transit_free=transit,
        )

    plan = planned(choice)
    if objective == "time":  # the program's tours are bounds: the fewest stops may be faster
        fewest = choose_stops(table, objective="stops", method=method, stop_time=t_stop)
        other = planned(fewest)
        if other.total_time < plan.total_time:
            plan = other
    return _strict(plan, strict)


def naive_plan(
    arm: Arm,
    rail: Rail,
    fruit: ArrayLike,
    *,
    interval: float,
    speed: float = SPEED,
    stop_time: float = STOP_TIME,
    **reach: Any,
) -> RowPlan:
    """The plan a simple harvester follows: stop every ``interval``, pick in the order of ``s``.

    Stops from ``s_min`` every ``interval`` [m]; at each, every fruit it can
    harvest that an earlier stop did not, in the order of their position along
    the rail. The fruit no naive stop reaches are listed as unreachable.

    Args:
        arm: The arm.
        rail: The rail.
        fruit: Fruit positions [m], greenhouse frame, shape ``(N, 3)``.
        interval: Distance between stops [m] > 0.
        speed: The vehicle's speed [m/s].
        stop_time: The cost of one stop [s].
        **reach: The options of :func:`row_reach` except ``stops`` and ``spacing``.

    Returns:
        A :class:`RowPlan` (method ``"naive"``).
    """
    gap = as_float(interval, "interval", positive=True, unit="m")
    v = as_float(speed, "speed", positive=True, maximum=100.0, unit="m/s")
    t_stop = as_float(stop_time, "stop_time", nonnegative=True, maximum=1e6, unit="s")
    for key in ("stops", "spacing"):
        if key in reach:
            raise InvalidArgumentError(
                key, "not given to naive_plan (it takes interval)", repr(reach[key])
            )
    if not (rail.s_max - rail.s_min) / gap < 1e6:
        raise InvalidArgumentError("interval", "at most 1e6 stops along the rail", f"{gap!r} m")
    stops = np.arange(rail.s_min, rail.s_max + 1e-9, gap)
    table = row_reach(arm, rail, fruit, stops=stops, **reach)
    reachable = table.reachable
    first = np.where(reachable.any(axis=1), reachable.argmax(axis=1), -1).astype(np.int64)
    vmax, amax, law, approach, dwell = _options(arm, table)
    return build_plan(
        arm,
        rail,
        table,
        first,
        vmax=vmax,
        amax=amax,
        law=law,
        approach=approach,
        dwell=dwell,
        speed=v,
        stop_time=t_stop,
        method="naive",
        order_by_s=True,
        transit_free=_transit(arm, rail, reach),
    )
