"""The row's plan: where the vehicle stops, which fruit each stop picks and in what order.

The time of a plan is the travel along the rail (``s_min`` to ``s_max`` at the
vehicle's speed), plus ``stop_time`` per stop, plus each stop's cycle: from
home through every fruit's approach line, cut and retreat in the stop's
order, and home again (move durations from :mod:`._timing`, the estimate the
choice of stops used). At the end of each retreat the gripper lets the fruit
go into the vehicle's tube, so the arm moves on from there to the next fruit's
line. :meth:`RowPlan.trajectory` plans a stop's cycle on the controller
clock with :func:`cukekin.plan_cycle` (its approach and retreat lines the same
straight lines the table checked); :meth:`RowPlan.stream` sends them stop by
stop through a :class:`cukekin.canbus.SetpointStreamer`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from types import MappingProxyType
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import BoolArray, FloatArray, IntArray
from .._validate import as_float, describe, frozen
from ..collision import Scene
from ..model import Arm
from ..motion import HarvestCycle, Waypoint, plan_cycle
from ._fields import floats, integers
from ._order import EXACT_FRUIT, harvest_order, tour_cost
from ._plan_json import load_plan, save_plan
from ._rail import Rail
from ._table import RowReach
from ._timing import MoveLaw, move_time

__all__ = ["RowPlan", "StopPlan", "TransitCheck", "build_plan"]

TransitCheck = Callable[[float, FloatArray, FloatArray], BoolArray]
"""``free(s, qa (K, n), qb (K, n))``: whether each straight joint move ``qa -> qb`` at stop ``s``
is free of the plant."""


@dataclass(frozen=True, eq=False)
class StopPlan:
    """One stop of a plan.

    Attributes:
        s: Where the vehicle stands [m] along the rail.
        fruit: The fruit indices it picks, in harvest order.
        q_grasp: Joint values at each fruit [rad], shape ``(k, n)``, in that order.
        q_pre: Joint values at each approach line's far end [rad], ``(k, n)``.
        cycle_time: The stop's estimated cycle [s], home to home.
        via_home: Per fruit, whether the arm goes through home on its way to
            that fruit's line from the one before (the direct move hits the
            plant); the first is reached from home anyway.
    """

    s: float
    fruit: tuple[int, ...]
    q_grasp: FloatArray
    q_pre: FloatArray
    cycle_time: float
    via_home: tuple[bool, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "s", as_float(self.s, "s", unit="m"))
        fruit = integers(self, "fruit", (None,), np.int64)
        if fruit.size and fruit.min() < 0:
            raise InvalidArgumentError("fruit", "fruit indices >= 0", str(fruit.tolist()))
        object.__setattr__(self, "fruit", tuple(int(i) for i in fruit))
        q = floats(self, "q_grasp", (fruit.size, None))
        floats(self, "q_pre", q.shape)
        time = as_float(self.cycle_time, "cycle_time", nonnegative=True, unit="s")
        object.__setattr__(self, "cycle_time", time)
        if not isinstance(self.via_home, (tuple, list)) or not all(
            isinstance(v, (bool, np.bool_)) for v in self.via_home
        ):
            raise InvalidArgumentError("via_home", "a tuple of bool", describe(self.via_home))
        object.__setattr__(self, "via_home", tuple(bool(v) for v in self.via_home))
        if not self.via_home:
            object.__setattr__(self, "via_home", (False,) * len(self.fruit))
        if len(self.via_home) != len(self.fruit):
            raise InvalidArgumentError("via_home", f"{len(self.fruit)} flags", repr(self.via_home))


@dataclass(frozen=True, eq=False, repr=False)
class RowPlan:
    """A row's harvest: stops, fruit per stop, harvest order, times; trajectories on demand.

    Attributes:
        rail: The rail.
        fruit: The row's fruit [m], greenhouse frame, shape ``(N, 3)``.
        names: The fruit's obstacle names ("" where none).
        stops: The stops in order of ``s``.
        unreachable: ``{fruit index: reason}`` of the fruit no stop picks.
        home: The arm's rest configuration [rad], shape ``(n,)``.
        law: The moves' time law.
        vmax: Joint velocity limits [rad/s], shape ``(n,)``.
        amax: Joint acceleration limits [rad/s^2], shape ``(n,)``.
        approach: The approach and retreat lines' length [m].
        dwell: The cut's time at each fruit [s].
        speed: The vehicle's speed on the rail [m/s].
        stop_time: The cost of one stop [s] (brake, settle, start).
        method: How the stops were chosen (``"exact"``, ``"greedy"``, ``"naive"``).
        arm: The arm (not saved: :meth:`load` takes it), or None.
    """

    rail: Rail
    fruit: FloatArray
    names: tuple[str, ...]
    stops: tuple[StopPlan, ...]
    unreachable: Mapping[int, str]
    home: FloatArray
    law: MoveLaw
    vmax: FloatArray
    amax: FloatArray
    approach: float
    dwell: float
    speed: float
    stop_time: float
    method: str
    arm: Arm | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.rail, Rail):
            raise InvalidArgumentError("rail", "a Rail", describe(self.rail))
        if not isinstance(self.stops, tuple) or not all(
            isinstance(s, StopPlan) for s in self.stops
        ):
            raise InvalidArgumentError("stops", "a tuple of StopPlan", describe(self.stops))
        if self.arm is not None and not isinstance(self.arm, Arm):
            raise InvalidArgumentError("arm", "an Arm or None", describe(self.arm))
        if self.law not in ("time-optimal", "cycloid"):
            raise InvalidArgumentError("law", "'time-optimal' or 'cycloid'", repr(self.law))
        for name in ("approach", "speed"):
            object.__setattr__(self, name, as_float(getattr(self, name), name, positive=True))
        for name in ("dwell", "stop_time"):
            object.__setattr__(self, name, as_float(getattr(self, name), name, nonnegative=True))
        count = floats(self, "fruit", (None, 3)).shape[0]
        n = floats(self, "home", (None,)).size
        for name in ("vmax", "amax"):
            if not (floats(self, name, (n,)) > 0).all():
                raise InvalidArgumentError(name, "limits > 0", str(getattr(self, name).tolist()))
        if not isinstance(self.names, tuple) or not all(isinstance(s, str) for s in self.names):
            raise InvalidArgumentError("names", "a tuple of str", describe(self.names))
        if not isinstance(self.method, str):
            raise InvalidArgumentError("method", "a str", describe(self.method))
        picked = [i for stop in self.stops for i in stop.fruit]
        if (
            len(self.names) != count
            or len(set(picked)) != len(picked)
            or any(i >= count for i in picked)
            or any(stop.q_grasp.shape[1] != n for stop in self.stops if stop.fruit)
        ):
            raise InvalidArgumentError(
                "stops", "each fruit picked once, a name per fruit", "others"
            )
        if not isinstance(self.unreachable, Mapping) or not all(
            type(k) is int and 0 <= k < count and isinstance(v, str)
            for k, v in self.unreachable.items()
        ):
            raise InvalidArgumentError(
                "unreachable", "{fruit index: reason}", describe(self.unreachable)
            )
        # A read-only view: the plan's record of what it cannot pick stays the plan's.
        object.__setattr__(self, "unreachable", MappingProxyType(dict(self.unreachable)))

    def __reduce__(self) -> tuple[Any, ...]:
        # The read-only view of `unreachable` does not pickle: rebuild from a plain dict.
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values["unreachable"] = dict(self.unreachable)
        return (type(self), tuple(values.values()))

    @property
    def travel_time(self) -> float:
        """Driving the rail from ``s_min`` to ``s_max`` [s]."""
        return (self.rail.s_max - self.rail.s_min) / self.speed

    @property
    def harvested(self) -> int:
        """How many fruit the plan picks."""
        return sum(len(stop.fruit) for stop in self.stops)

    @property
    def total_time(self) -> float:
        """Travel, stops and cycles [s]."""
        return self.travel_time + sum(self.stop_time + stop.cycle_time for stop in self.stops)

    @property
    def fruit_per_hour(self) -> float:
        """Estimated throughput: fruit picked per hour of the whole row."""
        return 3600.0 * self.harvested / self.total_time if self.total_time > 0 else 0.0

    def trajectory(self, k: int) -> HarvestCycle:
        """Stop ``k``'s cycle on the controller clock (:func:`cukekin.plan_cycle`, no checker).

        Home, then for each fruit the joint move to its line, the straight
        approach, the cut (``dwell``), the straight retreat; home again.

        Raises:
            InvalidArgumentError: no arm (a loaded plan takes one), or a bad ``k``.
        """
        if self.arm is None:
            raise InvalidArgumentError("arm", "the plan's arm (RowPlan.load(path, arm))", "None")
        if not isinstance(k, int) or not 0 <= k < len(self.stops):
            raise InvalidArgumentError("k", f"a stop index in [0, {len(self.stops)})", repr(k))
        return _cycle(self, k)

    def stream(
        self, streamer: Any, *, move_vehicle: Callable[[float], None] | None = None
    ) -> list[Any]:
        """Send the plan stop by stop through ``streamer``; ``move_vehicle(s)`` before each stop.

        Args:
            streamer: A :class:`cukekin.canbus.SetpointStreamer` (its arm's limits
                check every set-point before the stop's first frame goes out).
            move_vehicle: Called with the next stop's ``s`` [m]; it returns once
                the vehicle stands there. None: the vehicle is moved elsewhere.

        Returns:
            One :class:`cukekin.canbus.StreamReport` per stop.

        Raises:
            CukekinError: a stop's cycle cannot be planned, or the streamer
                refuses its set-points (limits, steps); every stop is planned
                and checked before the vehicle moves, so nothing was sent.
        """
        if move_vehicle is not None and not callable(move_vehicle):
            raise InvalidArgumentError("move_vehicle", "a callable or None", describe(move_vehicle))
        # Plan and check the whole row first: a bad stop found half way would leave the row
        # half harvested, the vehicle somewhere along it.
        cycles = [self.trajectory(k) for k in range(len(self.stops))]
        for cycle in cycles:
            if callable(getattr(streamer, "setpoint_counts", None)):
                streamer.setpoint_counts(cycle)  # the joint limits (and the period)
            if callable(getattr(streamer, "check_steps", None)):
                streamer.check_steps(np.asarray(cycle.q))  # the velocity and acceleration
        reports = []
        for stop, cycle in zip(self.stops, cycles, strict=True):
            if move_vehicle is not None:
                move_vehicle(stop.s)
            reports.append(streamer.stream(cycle))
        return reports

    def check(self, scene: Scene, *, margin: float = 0.0) -> tuple[Any, ...]:
        """The first collision of each stop's cycle with ``scene``, at every clock sample.

        A fruit's approach, cut and retreat leave that fruit out (its ``touches``).

        Args:
            scene: The plant, greenhouse frame.
            margin: Clearance [m] the samples keep.

        Returns:
            One ``StopCollision(stop, time, pair)`` per colliding stop; empty when free.
        """
        from ._plan_check import check_plan

        return check_plan(self, scene, margin=margin)

    def summary(self) -> str:
        """The plan in lines: totals, then one line per stop, then the unreachable fruit."""
        lines = [
            f"row plan ({self.method}): {len(self.stops)} stops, {self.harvested} of "
            f"{self.fruit.shape[0]} fruit, {self.total_time:.1f} s "
            f"(travel {self.travel_time:.1f} s at {self.speed:g} m/s, "
            f"stops {len(self.stops) * self.stop_time:.1f} s, "
            f"cycles {sum(s.cycle_time for s in self.stops):.1f} s), "
            f"{self.fruit_per_hour:.0f} fruit/h",
        ]
        for k, stop in enumerate(self.stops):
            lines.append(
                f"  stop {k:>3} at s = {stop.s * 1000:9.1f} mm: {len(stop.fruit):>3} fruit in "
                f"{stop.cycle_time:6.2f} s, order {list(stop.fruit)}"
            )
        for i, why in self.unreachable.items():
            label = f" ({self.names[i]})" if self.names[i] else ""
            lines.append(f"  unreachable: fruit {i}{label}: {why}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return (
            f"RowPlan({len(self.stops)} stops, {self.harvested}/{self.fruit.shape[0]} fruit, "
            f"{self.total_time:.1f} s, {self.fruit_per_hour:.0f} fruit/h, {self.method})"
        )

    def save(self, path: Any) -> None:
        """Write the plan as JSON (``{"format": "cukekin-row-plan", "version": 1, ...}``)."""
        save_plan(self, path)

    @classmethod
    def load(cls, path: Any, arm: Arm | None = None) -> RowPlan:
        """Read a plan :meth:`save` wrote (at most ``MAX_PLAN_BYTES``); ``arm`` plans its moves."""
        fields = load_plan(path, arm)
        fields["stops"] = tuple(StopPlan(**stop) for stop in fields["stops"])
        return cls(**fields)


def _cycle(plan: RowPlan, k: int) -> HarvestCycle:
    arm = plan.arm
    assert arm is not None
    stop = plan.stops[k]
    home = tuple(float(v) for v in plan.home)
    waypoints = [Waypoint("home", q=home)]
    for i, q, via in zip(stop.fruit, stop.q_grasp, stop.via_home, strict=True):
        touches = (plan.names[i],) if plan.names[i] else ()
        grasp = tuple(float(v) for v in q)
        if via and len(waypoints) > 1:
            waypoints.append(Waypoint(f"home{i}", q=home))
        waypoints.append(Waypoint(f"grasp{i}", q=grasp, approach=plan.approach, touches=touches))
        waypoints.append(
            Waypoint(
                f"cut{i}",
                q=grasp,
                duration=plan.dwell if plan.dwell > 0 else None,
                retreat=plan.approach,
                touches=touches,
            )
        )
    waypoints.append(Waypoint("home", q=home))
    return plan_cycle(arm, waypoints, vmax=plan.vmax, amax=plan.amax, law=plan.law)


def stop_order(
    table: RowReach,
    fruit: Sequence[int],
    stop: int,
    vmax: FloatArray,
    amax: FloatArray,
    law: MoveLaw,
    dwell: float,
    *,
    by_s: FloatArray | None = None,
    transit_free: TransitCheck | None = None,
) -> tuple[list[int], FloatArray, FloatArray, float, tuple[bool, ...]]:
    """The order of ``fruit`` at ``stop`` (shortest tour, or by ``by_s``), its cycle, via-homes.

    With ``transit_free``, a direct move between two lines that hits the plant
    costs (and takes) the way through home instead.
    """
    rows = [table.pair_index(i, stop) for i in fruit]
    q_pre = table.q_pre[rows]
    nodes = np.concatenate([table.home[None], q_pre])
    cost = move_time(nodes[:, None] - nodes[None], vmax, amax, law)
    blocked = np.zeros(cost.shape, dtype=bool)
    if transit_free is not None and len(fruit) > 1:
        a, b = np.triu_indices(len(fruit), 1)
        free = transit_free(float(table.stops[stop]), q_pre[a], q_pre[b])
        blocked[a[~free] + 1, b[~free] + 1] = blocked[b[~free] + 1, a[~free] + 1] = True
        via = cost[:, :1] + cost[:1, :]
        cost = np.where(blocked, via, cost)
    if by_s is None:
        order = harvest_order(cost, exact_limit=EXACT_FRUIT)
    else:
        order = np.argsort(by_s[list(fruit)], kind="stable") + 1
    lines = float(table.service_time[rows].sum())
    time = tour_cost(cost, order) + lines
    picked = [fruit[j - 1] for j in order]
    chosen = [rows[j - 1] for j in order]
    path = [0, *order.tolist()]
    via_home = tuple(bool(blocked[path[k], path[k + 1]]) for k in range(len(order)))
    return picked, table.q_grasp[chosen], table.q_pre[chosen], time, via_home


def build_plan(
    arm: Arm | None,
    rail: Rail,
    table: RowReach,
    assignment: IntArray,
    *,
    vmax: FloatArray,
    amax: FloatArray,
    law: MoveLaw,
    approach: float,
    dwell: float,
    speed: float,
    stop_time: float,
    method: str,
    order_by_s: bool = False,
    transit_free: TransitCheck | None = None,
) -> RowPlan:
    """The :class:`RowPlan` of ``assignment`` (per fruit, a stop index of ``table``, -1: none)."""
    along = rail.project(table.fruit) if order_by_s else None
    stops = []
    for j in np.unique(assignment[assignment >= 0]):
        fruit = [int(i) for i in np.flatnonzero(assignment == j)]
        picked, qg, qp, time, via = stop_order(
            table, fruit, int(j), vmax, amax, law, dwell, by_s=along, transit_free=transit_free
        )
        stops.append(
            StopPlan(
                float(table.stops[j]),
                tuple(picked),
                frozen(np.array(qg)),
                frozen(np.array(qp)),
                time,
                via,
            )
        )
    reasons = table.unreachable()
    missed = {
        int(i): reasons.get(int(i), "not picked by this plan's stops")
        for i in np.flatnonzero(assignment < 0)
    }
    return RowPlan(
        rail=rail,
        fruit=table.fruit,
        names=table.names,
        stops=tuple(stops),
        unreachable=missed,
        home=table.home,
        law=law,
        vmax=frozen(np.array(vmax)),
        amax=frozen(np.array(amax)),
        approach=approach,
        dwell=dwell,
        speed=speed,
        stop_time=stop_time,
        method=method,
        arm=arm,
    )
