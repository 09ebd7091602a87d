"""The viewer draws a rail row (issue 37 items 2 and 4): the fruit coloured by how many stops
reach them, and a plan's stops with each stop's fruit in its colour."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

import cukekin as ck
from cukekin.view._nodes import shape_color
from cukekin.view._row import MAX_SPHERES, RAIL_COLOR, STOP_COLORS, UNREACHABLE_COLOR, count_color
from cukekin.view._shapes import read_scene

pytest.importorskip("viser")
pytest.importorskip("scipy")
ARM = ck.CucumberArm()


@pytest.fixture(scope="module")
def row() -> tuple[ck.Rail, ck.RowReach, ck.RowPlan]:
    plants, rail = ck.rail_row(6, seed=4)
    fruit = np.vstack([plants.fruit_centers, [[3.0, 0.0, 0.5]]])  # the last out of every reach
    table = ck.row_reach(ARM, rail, fruit, spacing=0.25)
    plan = ck.plan_row(ARM, rail, fruit, table=table, method="greedy")
    return rail, table, plan


@pytest.fixture
def viewer() -> Iterator[ck.Viewer]:
    with ck.Viewer(ARM, port=0) as v:
        yield v


def _base(rail: ck.Rail, s: float, points: np.ndarray) -> np.ndarray:
    out: np.ndarray = rail.to_base(s, points)
    return out


def _nodes(viewer: ck.Viewer, prefix: str) -> list[Any]:
    return [h for h in viewer._row if h.name.startswith(prefix)]


def test_the_fruit_are_coloured_by_the_stops_that_reach_them(row: Any, viewer: ck.Viewer) -> None:
    rail, table, _ = row
    counts = table.stops_reaching
    assert counts[-1] == 0 and counts.max() > 0
    viewer.show_reach(table, rail)
    drawing = viewer._row_drawing
    assert drawing is not None
    s = float(table.stops[table.stops.size // 2])
    assert drawing.s == s
    fruit = _nodes(viewer, "/row/fruit/")
    assert [h.name for h in fruit] == [f"/row/fruit/{i}" for i in range(len(table.fruit))]
    expected = _base(rail, s, table.fruit)
    np.testing.assert_allclose([h.position for h in fruit], expected, atol=1e-6)
    most = int(counts.max())
    for handle, count in zip(fruit, counts, strict=True):
        assert tuple(handle.color) == count_color(int(count), most)
    assert tuple(fruit[-1].color) == UNREACHABLE_COLOR
    assert count_color(1, most) != count_color(most, most) or most == 1
    (line,) = _nodes(viewer, "/row/rail")
    np.testing.assert_allclose(line.points[:, 0], _base(rail, s, rail.points)[:-1], atol=1e-6)
    stops = _nodes(viewer, "/row/stops/")
    assert len(stops) == table.stops.size
    assert all(tuple(h.color) == RAIL_COLOR for h in stops)
    assert "no stop reaches it" in viewer._legend and f"{most} stops reach it" in viewer._legend
    assert viewer._legend.count("<div>") == len(viewer._legend_rows) + len(drawing.legend)


def test_the_arm_stands_at_the_chosen_stop(row: Any, viewer: ck.Viewer) -> None:
    rail, table, _ = row
    s = float(table.stops[0])
    viewer.show_reach(table, rail, s=s)
    (first,) = [h for h in viewer._row if h.name == "/row/stops/0"]
    np.testing.assert_allclose(
        first.position, _base(rail, s, rail.carriage_to_greenhouse(s)[:3, 3])
    )
    with pytest.raises(ck.InvalidArgumentError):
        viewer.show_reach(table, rail, s=rail.s_max + 1.0)


def test_a_plan_colours_each_stops_fruit_and_marks_the_stops(row: Any, viewer: ck.Viewer) -> None:
    rail, _, plan = row
    assert plan.stops and 6 in plan.unreachable
    viewer.show_reach(row[1], rail)  # replaced, not added to
    viewer.show_row_plan(plan, stop=len(plan.stops) - 1)
    drawing = viewer._row_drawing
    assert drawing is not None
    s = plan.stops[-1].s
    assert drawing.s == s
    fruit = _nodes(viewer, "/row/fruit/")
    assert len(fruit) == len(plan.fruit)
    np.testing.assert_allclose([h.position for h in fruit], _base(rail, s, plan.fruit), atol=1e-6)
    for k, stop in enumerate(plan.stops):
        for i in stop.fruit:
            assert tuple(fruit[i].color) == STOP_COLORS[k % len(STOP_COLORS)]
    for i in plan.unreachable:
        assert tuple(fruit[i].color) == UNREACHABLE_COLOR
    markers = _nodes(viewer, "/row/stops/")
    assert len(markers) == len(plan.stops)
    on_rail = rail.carriage_to_greenhouse(np.array([x.s for x in plan.stops]))[:, :3, 3]
    np.testing.assert_allclose([h.position for h in markers], _base(rail, s, on_rail), atol=1e-6)
    assert "stop 0 (s = " in viewer._legend and "fruit no stop picks" in viewer._legend
    assert len(viewer._row) == 1 + len(plan.stops) + len(plan.fruit)


def test_a_plan_plays_its_stops_cycle(row: Any, viewer: ck.Viewer) -> None:
    _, _, plan = row
    viewer.show_row_plan(plan, play=True, speed=50.0)
    assert viewer.playing and viewer._trajectory is not None
    assert viewer._trajectory.duration == pytest.approx(plan.trajectory(0).duration)


def test_bad_input_names_the_argument(row: Any, viewer: ck.Viewer) -> None:
    rail, table, plan = row
    yes: Any = "yes"
    far = SimpleNamespace(rail=rail, fruit=plan.fruit, stops=(SimpleNamespace(s=1e9, fruit=(0,)),))
    bare = SimpleNamespace(rail=rail, fruit=plan.fruit, stops=(plan.stops[0],))
    other = SimpleNamespace(fruit=table.fruit, stops=table.stops + 1e3, stops_reaching=np.ones(7))
    two = ck.sampled_cycloidal(np.zeros(2), np.ones(2), duration=1.0)
    other_arm = SimpleNamespace(
        rail=rail, fruit=plan.fruit, stops=plan.stops, trajectory=lambda k: two
    )
    no_stops = dataclasses.replace(plan, stops=())  # a RowPlan that picks nothing
    cases: list[tuple[str, Any]] = [
        ("table", lambda: viewer.show_reach("a table", rail)),
        ("table", lambda: viewer.show_reach(plan, rail)),  # a plan has no stops_reaching
        ("rail", lambda: viewer.show_reach(table, "a rail")),
        ("plan", lambda: viewer.show_row_plan(table)),
        ("plan", lambda: viewer.show_row_plan(no_stops)),
        ("stop", lambda: viewer.show_row_plan(plan, stop=len(plan.stops))),
        ("stop", lambda: viewer.show_row_plan(plan, stop=True)),
        ("play", lambda: viewer.show_row_plan(plan, play=yes)),
        ("speed", lambda: viewer.show_row_plan(plan, play=True, speed=float("nan"))),
        ("plan", lambda: viewer.show_row_plan(far)),  # a stop off its rail
        ("plan", lambda: viewer.show_row_plan(bare, play=True)),  # no trajectory(k)
        ("table", lambda: viewer.show_reach(other, rail, s=rail.s_min)),  # another rail's table
        ("trajectory", lambda: viewer.show_row_plan(other_arm, play=True)),  # 2 joints, not 4
    ]
    for argument, call in cases:
        with pytest.raises(ck.CukekinError) as caught:
            call()
        assert getattr(caught.value, "argument", None) == argument, (argument, caught.value)
    empty = SimpleNamespace(fruit=np.zeros((0, 3)), stops=np.zeros(0), stops_reaching=np.zeros(0))
    with pytest.raises(ck.InvalidArgumentError, match=r"^table"):
        viewer.show_reach(empty, rail)
    assert viewer._row == []  # nothing drawn by a refused call


def test_a_large_row_is_one_point_cloud_of_the_same_colours(viewer: ck.Viewer) -> None:
    rail = ck.Rail.line((0.0, -50.0, 0.0), (0.0, 50.0, 0.0))
    n = MAX_SPHERES + 1
    counts = np.arange(n) % 4
    table = SimpleNamespace(
        fruit=np.random.default_rng(0).uniform(-1, 1, (n, 3)) * (1.0, 50.0, 1.0),
        stops=np.linspace(1.0, 99.0, 50),
        stops_reaching=counts,
    )
    viewer.show_reach(table, rail)
    (cloud,) = _nodes(viewer, "/row/fruit")
    assert cloud.name == "/row/fruit"
    s = float(table.stops[25])  # the middle candidate
    np.testing.assert_allclose(cloud.points, _base(rail, s, table.fruit), atol=1e-5)
    expected = np.array([count_color(int(c), 3) for c in counts], dtype=np.uint8)
    np.testing.assert_array_equal(cloud.colors, expected)


def test_the_drawn_arm_reaches_each_fruit_of_its_stop(row: Any, viewer: ck.Viewer) -> None:
    _, _, plan = row
    for k, stop in enumerate(plan.stops):
        viewer.show_row_plan(plan, stop=k)
        drawing = viewer._row_drawing
        assert drawing is not None
        for q, i in zip(stop.q_grasp, stop.fruit, strict=True):
            np.testing.assert_allclose(ARM.fk(q)[:3, 3], drawing.fruit[i], atol=1e-9)


def test_the_plant_is_drawn_in_the_same_frame_as_the_row(row: Any, viewer: ck.Viewer) -> None:
    rail, table, plan = row
    plants, _ = ck.rail_row(6, seed=4)
    shapes, _ = read_scene(plants.scene)
    for which in ("reach", "plan"):
        if which == "reach":
            viewer.show_reach(table, rail, scene=plants.scene)
        else:
            viewer.show_row_plan(plan, scene=plants.scene)
        drawing = viewer._row_drawing
        assert drawing is not None
        drawn = _nodes(viewer, "/row/scene/")
        assert [h.name for h in drawn] == [f"/row/scene/{k}_{s.name}" for k, s in enumerate(shapes)]
        for handle, shape in zip(drawn, shapes, strict=True):
            np.testing.assert_allclose(
                handle.position, _base(rail, drawing.s, shape.center), atol=1e-6
            )
            assert tuple(handle.color) == shape_color(shape)
        assert "stems" in viewer._legend and "fruit (obstacle)" in viewer._legend
    with pytest.raises(ck.InvalidArgumentError, match=r"^scene"):
        viewer.show_reach(table, rail, scene=[{"center": [0, 0, 0], "radius": -1.0}])
