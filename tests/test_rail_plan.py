"""cukekin.plan_row / naive_plan / RowPlan: stops, order, times, trajectories, JSON, CAN."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import cukekin as ck

pytest.importorskip("scipy")
ARM = ck.CucumberArm()


@pytest.fixture(scope="module")
def row() -> tuple[ck.PlantRow, ck.Rail, ck.RowReach]:
    plants, rail = ck.rail_row(24, seed=4)
    stops = np.arange(rail.s_min, rail.s_max + 1e-9, 0.1)
    table = ck.row_reach(
        ARM, rail, plants.fruit_centers, stops=stops, scene=plants.scene, names=plants.fruit_names
    )
    return plants, rail, table


def _plan(row: tuple[ck.PlantRow, ck.Rail, ck.RowReach], **kwargs: Any) -> ck.RowPlan:
    plants, rail, table = row
    return ck.plan_row(ARM, rail, plants.fruit_centers, table=table, **kwargs)


def test_every_reachable_fruit_is_picked_once_from_a_stop_that_reaches_it(row: Any) -> None:
    plants, rail, table = row
    plan = _plan(row)
    picked = [i for stop in plan.stops for i in stop.fruit]
    reachable = set(np.flatnonzero(table.reasons() == ck.Reach.OK).tolist())
    assert sorted(picked) == sorted(reachable) and len(set(picked)) == len(picked)
    assert set(plan.unreachable) == set(range(24)) - reachable
    s = [stop.s for stop in plan.stops]
    assert s == sorted(s)
    for stop in plan.stops:
        j = int(np.flatnonzero(table.stops == stop.s)[0])
        for i, q in zip(stop.fruit, stop.q_grasp, strict=True):
            assert table.reachable[i, j]
            np.testing.assert_allclose(
                rail.tool_to_greenhouse(ARM, stop.s, q)[:3, 3], plants.fruit_centers[i], atol=1e-9
            )
    cycles = sum(stop.cycle_time for stop in plan.stops)
    assert plan.total_time == pytest.approx(
        plan.travel_time + len(plan.stops) * plan.stop_time + cycles
    )
    assert plan.fruit_per_hour == pytest.approx(3600 * plan.harvested / plan.total_time)
    assert "fruit/h" in plan.summary() and "RowPlan(" in repr(plan)


def test_fewest_stops_and_least_time(row: Any) -> None:
    fewest = _plan(row, objective="stops", method="exact")
    fastest = _plan(row, objective="time", method="exact")
    greedy = _plan(row, objective="stops", method="greedy")
    assert len(fewest.stops) <= len(fastest.stops) and len(fewest.stops) <= len(greedy.stops)
    assert fastest.total_time <= fewest.total_time + 1e-6  # the orders are each stop's best
    assert fewest.method == "exact" and greedy.method == "greedy"


def test_the_plan_beats_the_naive_one_on_the_same_stops(row: Any) -> None:
    plants, rail, _ = row
    naive = ck.naive_plan(
        ARM, rail, plants.fruit_centers, interval=0.5, scene=plants.scene, names=plants.fruit_names
    )
    assert naive.method == "naive" and len(naive.stops) >= 1
    for stop in naive.stops:  # in the order of s along the rail
        along = rail.project(plants.fruit_centers[list(stop.fruit)])
        assert list(along) == sorted(along)
    if naive.harvested == _plan(row).harvested:  # the naive stops are among the candidates
        assert _plan(row).total_time <= naive.total_time + 1e-6


def test_the_order_at_a_stop_is_the_shortest_tour(row: Any) -> None:
    import itertools

    from cukekin.rail._timing import move_time

    plan = _plan(row)
    stop = max(plan.stops, key=lambda s: len(s.fruit))
    nodes = np.concatenate([plan.home[None], stop.q_pre])
    cost = move_time(nodes[:, None] - nodes[None], plan.vmax, plan.amax, plan.law)
    got = (
        cost[0, 1]
        + sum(cost[k, k + 1] for k in range(1, len(stop.fruit)))
        + cost[len(stop.fruit), 0]
    )
    best = min(
        cost[0, p[0]] + sum(cost[p[k], p[k + 1]] for k in range(len(p) - 1)) + cost[p[-1], 0]
        for p in itertools.permutations(range(1, len(stop.fruit) + 1))
    )
    assert got == pytest.approx(best)


def test_trajectories_are_within_the_limits_and_reach_each_fruit(row: Any) -> None:
    plants, rail, _ = row
    plan = _plan(row)
    stop = plan.stops[0]
    cycle = plan.trajectory(0)
    assert ck.check_limits(cycle, ARM).ok
    assert cycle.duration == pytest.approx(stop.cycle_time, rel=0.05, abs=0.05 * len(stop.fruit))
    for i in stop.fruit:
        k = cycle.sample_index(f"grasp{i}")
        tool = rail.tool_to_greenhouse(ARM, stop.s, cycle.q[k])
        np.testing.assert_allclose(tool[:3, 3], plants.fruit_centers[i], atol=1e-6)
    np.testing.assert_allclose(cycle.q[0], plan.home)
    np.testing.assert_allclose(cycle.q[-1], plan.home)
    with pytest.raises(ck.InvalidArgumentError):
        plan.trajectory(len(plan.stops))


def test_json_round_trip(row: Any, tmp_path: Path) -> None:
    plan = _plan(row)
    path = tmp_path / "plan.json"
    plan.save(path)
    back = ck.RowPlan.load(path, ARM)
    assert repr(back) == repr(plan) and back.unreachable == plan.unreachable
    np.testing.assert_array_equal(back.fruit, plan.fruit)
    np.testing.assert_array_equal(back.rail.points, plan.rail.points)
    for a, b in zip(back.stops, plan.stops, strict=True):
        assert (a.s, a.fruit, a.cycle_time) == (b.s, b.fruit, b.cycle_time)
        np.testing.assert_array_equal(a.q_grasp, b.q_grasp)
    np.testing.assert_array_equal(back.trajectory(0).q, plan.trajectory(0).q)
    with pytest.raises(ck.InvalidArgumentError, match="arm"):
        ck.RowPlan.load(path).trajectory(0)


@pytest.mark.parametrize(
    "edit",
    [
        lambda d: d.update(version=True),
        lambda d: d.update(format="cukekin-scene"),
        lambda d: d["stops"][0]["fruit"].append(d["stops"][0]["fruit"][0]),
        lambda d: d["stops"][0].update(s=1e9),
        lambda d: d.update(vmax=[-1.0] * 4),
        lambda d: d.update(names=["a"]),
        lambda d: d.pop("home"),
        lambda d: d.update(unreachable={str(d["stops"][0]["fruit"][0]): "picked too"}),
        lambda d: d["stops"].pop(),
    ],
)
def test_bad_plan_files_are_refused(row: Any, tmp_path: Path, edit: Any) -> None:
    plan = _plan(row)
    path = tmp_path / "plan.json"
    plan.save(path)
    data = json.loads(path.read_text())
    edit(data)
    path.write_text(json.dumps(data))
    with pytest.raises(ck.InvalidArgumentError):
        ck.RowPlan.load(path, ARM)


def test_hostile_plan_files(tmp_path: Path, row: Any) -> None:
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(ck.InvalidArgumentError, match="pipe"):
        ck.RowPlan.load(fifo)
    big = tmp_path / "big.json"
    with open(big, "wb") as handle:
        handle.truncate(ck.MAX_PLAN_BYTES + 1)  # sparse: read only up to the cap
    with pytest.raises(ck.InvalidArgumentError, match="MAX_PLAN_BYTES"):
        ck.RowPlan.load(big)
    nan = tmp_path / "nan.json"
    _plan(row).save(nan)
    nan.write_text(nan.read_text().replace('"speed": 0.3', '"speed": NaN'))
    with pytest.raises(ck.InvalidArgumentError):
        ck.RowPlan.load(nan)
    twice = tmp_path / "twice.json"
    twice.write_text('{"format": "cukekin-row-plan", "format": "x"}')
    with pytest.raises(ck.InvalidArgumentError, match="twice"):
        ck.RowPlan.load(twice)


@pytest.mark.parametrize(
    ("edit", "argument"),
    [
        (lambda d: d["stops"][0].update(q_grasp=[1.0, 2.0, 3.0]), "text.stops[0].q_grasp"),
        (lambda d: d["unreachable"].update({"\u00b3": "x"}), "text.unreachable"),
        (lambda d: d.update(vmax=[v * 1000 for v in d["vmax"]]), "text.vmax"),
        (lambda d: d.update(amax=[a * 1000 for a in d["amax"]]), "text.amax"),
        (lambda d: d["stops"][0]["q_grasp"][0].__setitem__(1, 10.0), "text.stops[0].q_grasp"),
        (lambda d: d["stops"][0]["q_grasp"][0].__setitem__(0, 0.2), "text.stops[0].q_grasp"),
        (lambda d: d["home"].__setitem__(0, 10.0), "text.home"),
    ],
)
def test_hostile_plan_edits_name_the_field(
    row: Any, tmp_path: Path, edit: Any, argument: str
) -> None:
    """Wrong sizes and keys raise ours; with the arm, rates, joints and grasps are checked."""
    path = tmp_path / "plan.json"
    _plan(row).save(path)
    data = json.loads(path.read_text())
    edit(data)
    path.write_text(json.dumps(data))
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.RowPlan.load(path, ARM)
    assert info.value.argument == argument


def test_a_plan_pickles_and_copies(row: Any) -> None:
    import copy
    import pickle

    plan = _plan(row)
    for other in (pickle.loads(pickle.dumps(plan)), copy.deepcopy(plan)):
        assert isinstance(other, ck.RowPlan) and other.summary() == plan.summary()
        assert dict(other.unreachable) == dict(plan.unreachable)
        assert (
            other.arm is not None and other.trajectory(0).n_samples == plan.trajectory(0).n_samples
        )


def test_stream_plans_every_stop_before_the_vehicle_moves(row: Any) -> None:
    import dataclasses

    plan = _plan(row)
    assert len(plan.stops) >= 2
    last = plan.stops[-1]
    bad = dataclasses.replace(last, q_grasp=np.full(last.q_grasp.shape, 10.0))
    broken = dataclasses.replace(plan, stops=(*plan.stops[:-1], bad))
    moves: list[float] = []
    sent: list[Any] = []

    class Streamer:
        def stream(self, q: Any) -> None:
            sent.append(q)

    with pytest.raises(ck.JointLimitError):
        broken.stream(Streamer(), move_vehicle=moves.append)
    assert moves == [] and sent == []


def test_a_plan_faster_than_the_arm_sends_nothing(row: Any) -> None:
    import dataclasses

    can = pytest.importorskip("can")
    from cukekin import canbus

    plan = _plan(row)
    fast = dataclasses.replace(plan, vmax=plan.vmax * 1000, amax=plan.amax * 1000)
    moves: list[float] = []
    with (
        can.Bus(interface="virtual", channel="rail-fast") as bus,
        can.Bus(interface="virtual", channel="rail-fast") as listener,
    ):
        streamer = canbus.SetpointStreamer(
            bus, period=0.01, clock=_Clock().clock, sleep=_Clock.sleep_for
        )
        with pytest.raises(canbus.SetpointStepError):
            fast.stream(streamer, move_vehicle=moves.append)
        assert listener.recv(timeout=0.05) is None
    assert moves == []


def test_streamed_stop_by_stop_through_the_can_link(row: Any) -> None:
    can = pytest.importorskip("can")
    from cukekin import canbus

    plan = _plan(row)
    moves: list[float] = []
    with can.Bus(interface="virtual", channel="rail-plan") as bus:
        streamer = canbus.SetpointStreamer(
            bus, period=0.01, clock=_Clock().clock, sleep=_Clock.sleep_for
        )
        reports = plan.stream(streamer, move_vehicle=moves.append)
    assert moves == [stop.s for stop in plan.stops]
    assert len(reports) == len(plan.stops) and all(r.completed for r in reports)
    assert [r.frames_sent for r in reports] == [
        plan.trajectory(k).n_samples for k in range(len(plan.stops))
    ]


class _Clock:
    now = 0.0

    def clock(self) -> float:
        _Clock.now += 1e-6
        return _Clock.now

    @staticmethod
    def sleep_for(seconds: float) -> None:
        _Clock.now += seconds


def test_bad_rows() -> None:
    rail = ck.Rail.line((0.0, -1.0, 0.0), (0.0, 1.0, 0.0))
    with pytest.raises(ck.InvalidArgumentError, match="empty"):
        ck.plan_row(ARM, rail, np.zeros((0, 3)))
    with pytest.raises(ck.CukekinError, match="no fruit of the row is reachable"):
        ck.plan_row(ARM, rail, [[5.0, 0.0, 0.5]], spacing=0.5)
    with pytest.raises(ck.CukekinError, match="1 of 2 fruit cannot be picked"):
        ck.plan_row(ARM, rail, [[0.7, 0.2, 0.67], [5.0, 0.0, 0.5]], spacing=0.5, strict=True)
    plan = ck.plan_row(ARM, rail, [[0.7, 0.2, 0.67], [5.0, 0.0, 0.5]], spacing=0.5)
    assert plan.unreachable == {1: "out of reach"} and "unreachable: fruit 1" in plan.summary()
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.plan_row(ARM, rail, [[0.7, 0.2, 0.67]], speed=0.0)
    assert info.value.argument == "speed"


def test_a_blocked_move_between_lines_goes_through_home(row: Any) -> None:
    from dataclasses import replace

    from cukekin.rail._plan import stop_order

    _plants, _rail, table = row
    plan = _plan(row)
    stop = max(plan.stops, key=lambda s: len(s.fruit))
    j = int(np.flatnonzero(table.stops == stop.s)[0])
    args = (table, list(stop.fruit), j, plan.vmax, plan.amax, plan.law, plan.dwell)
    _, _, _, free_time, free_via = stop_order(
        *args, transit_free=lambda s, a, b: np.ones(len(a), bool)
    )
    picked, qg, qp, time, via = stop_order(
        *args, transit_free=lambda s, a, b: np.zeros(len(a), bool)
    )
    assert not any(free_via) and via == (False,) + (True,) * (len(picked) - 1)
    assert time >= free_time  # every move between lines now returns home first
    blocked = replace(plan, stops=(ck.StopPlan(stop.s, tuple(picked), qg, qp, time, via),))
    cycle = blocked.trajectory(0)
    for i in picked[1:]:
        k = cycle.sample_index(f"home{i}")
        np.testing.assert_allclose(cycle.q[k], plan.home)
    assert cycle.duration == pytest.approx(time, rel=0.05)


def test_the_plan_of_a_row_is_free_of_the_plant_at_every_sample(row: Any) -> None:
    plants, rail, table = row
    plan = ck.plan_row(
        ARM, rail, plants.fruit_centers, table=table, scene=plants.scene, names=plants.fruit_names
    )
    assert plan.check(plants.scene) == ()
    post = ck.Scene()
    for obstacle in plants.scene.obstacles:
        post.add(obstacle)
    base = rail.base_to_greenhouse(plan.stops[0].s)
    post.add_sphere((base @ np.array([0.0, -0.4, 0.5, 1.0]))[:3], 0.2, "post")  # on home
    found = plan.check(post)
    assert found[0].stop == 0 and found[0].time == 0.0 and found[0].pair[1] == "post"


def test_a_plan_validates_itself(row: Any) -> None:
    from dataclasses import replace

    plan = _plan(row)
    for changes, argument in (
        ({"speed": 0.0}, "speed"),
        ({"law": "fast"}, "law"),
        ({"rail": "rail"}, "rail"),
        ({"stops": plan.stops + plan.stops[:1]}, "stops"),
        ({"names": ()}, "stops"),
    ):
        with pytest.raises(ck.InvalidArgumentError) as info:
            replace(plan, **changes)
        assert info.value.argument == argument
    with pytest.raises(TypeError):
        plan.unreachable[0] = "x"  # type: ignore[index]


def test_a_table_brings_its_own_options(row: Any) -> None:
    plants, rail, table = row
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.plan_row(ARM, rail, plants.fruit_centers, table=table, approach=0.05)
    assert info.value.argument == "approach"
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.plan_row(ARM, rail, plants.fruit_centers[:3], table=table)
    assert info.value.argument == "table"
    plan = _plan(row)
    assert plan.approach == table.approach and plan.dwell == table.dwell and plan.law == table.law
