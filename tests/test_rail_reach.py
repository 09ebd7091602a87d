"""cukekin.graspable and cukekin.row_reach: the batch grasp check and the row's table."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck

ARM = ck.CucumberArm()
PAPER = [0.7, 0.2, 0.67]  # the paper's experiment 1 [m]


def test_graspable_gives_each_reason() -> None:
    behind = [-0.7, 0.0, 0.5]  # the waist would turn beyond +-90 deg
    check = ck.graspable(ARM, [PAPER, [2.0, 0.0, 0.5], behind])
    assert [ck.Reach(s) for s in check.status] == [
        ck.Reach.OK,
        ck.Reach.OUT_OF_REACH,
        ck.Reach.OUT_OF_LIMITS,
    ]
    np.testing.assert_allclose(ARM.fk(check.q_grasp[0])[:3, 3], PAPER, atol=1e-12)
    # The line's far end is 100 mm back along the approach axis (radial, horizontal).
    axis = ARM.fk(check.q_grasp[0])[:3, 0]
    np.testing.assert_allclose(
        ARM.fk(check.q_pre[0])[:3, 3], np.array(PAPER) - 0.1 * axis, atol=1e-12
    )
    assert not check.q_grasp.flags.writeable and "OK: 1" in repr(check)


def test_a_direction_the_arm_cannot_take_is_refused() -> None:
    radial = np.array([0.7, 0.2, 0.0]) / np.hypot(0.7, 0.2)
    sideways = np.array([-0.2, 0.7, 0.0]) / np.hypot(0.7, 0.2)
    check = ck.graspable(ARM, [PAPER, PAPER], directions=[radial, sideways])
    assert [ck.Reach(s) for s in check.status] == [ck.Reach.OK, ck.Reach.APPROACH_ANGLE]
    tilted = radial * np.cos(0.2) + np.array([0, 0, np.sin(0.2)])
    up = ck.graspable(ARM, [PAPER], directions=[tilted])
    assert up.ok.all() and up.pitch[0] == pytest.approx(0.2)  # the pitch follows the direction


def test_the_line_must_stay_in_reach() -> None:
    # Right in front at 0.6 m: the fruit is reached, its line's far end (0.5 m) needs the
    # elbow past -90 deg.
    check = ck.graspable(ARM, [[0.6, 0.0, 0.65]])
    assert ck.Reach(check.status[0]) == ck.Reach.LINE_OUT_OF_REACH


def test_obstacles_on_the_line_block_and_the_grasped_fruit_is_excepted() -> None:
    scene = ck.Scene()
    scene.add_capsule([0.7, 0.2, 0.55], [0.7, 0.2, 0.80], 0.018, "fruit")  # around the grasp
    scene.add_sphere([0.64, 0.183, 0.67], 0.01, "leaf")  # on the line, 6 cm before the fruit
    checker = ck.CollisionChecker(ARM, scene)
    blocked = ck.graspable(ARM, [PAPER], checker=checker, touches=["fruit"])
    assert ck.Reach(blocked.status[0]) == ck.Reach.APPROACH_BLOCKED
    scene.remove("leaf")
    checker = ck.CollisionChecker(ARM, scene)
    free = ck.graspable(ARM, [PAPER], checker=checker, touches=["fruit"])
    touching = ck.graspable(ARM, [PAPER], checker=checker)  # the gripper's cutter meets the fruit
    assert free.ok.all() and not touching.ok.any()


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_free_touching_is_free_without_that_obstacle(seed: int) -> None:
    row = ck.plant_row(plants=3, fruit_per_plant=1, seed=1)
    checker = ck.CollisionChecker(ARM, row.scene)
    rng = np.random.default_rng(seed)
    q = rng.uniform(ARM.lower, ARM.upper, (16, 4))
    k = int(rng.integers(len(row.fruit_names)))
    name = row.fruit_names[k]
    index = row.scene.names.index(name)
    got = checker.free_touching(q, np.full(16, index))
    np.testing.assert_array_equal(got, checker.without(name).free(q))
    np.testing.assert_array_equal(checker.free_touching(q, np.full(16, -1)), checker.free(q))


def test_free_touching_refuses_bad_indices() -> None:
    checker = ck.CollisionChecker(ARM, ck.plant_row(plants=1).scene)
    q = np.zeros((2, 4))
    for touches, argument in (([0, 99], "touches"), ([0.5, 1.0], "touches"), ([0], "touches")):
        with pytest.raises(ck.InvalidArgumentError) as info:
            checker.free_touching(q, np.array(touches))
        assert info.value.argument == argument


def test_free_touching_refuses_a_uint64_index_that_wraps_to_minus_one() -> None:
    checker = ck.CollisionChecker(ARM, ck.plant_row(plants=1).scene)
    q = np.zeros((2, 4))
    with pytest.raises(ck.InvalidArgumentError) as info:
        checker.free_touching(q, np.array([0, 2**64 - 1], dtype=np.uint64))
    assert info.value.argument == "touches"
    ok = checker.free_touching(q, np.array([0, 1], dtype=np.uint64))
    np.testing.assert_array_equal(ok, checker.free_touching(q, np.array([0, 1])))
    assert checker.free_touching(np.zeros((0, 4)), []).shape == (0,)  # an empty batch, a list


def _moved(scene: ck.Scene, transform: np.ndarray) -> ck.Scene:
    out = ck.Scene()
    r, t = transform[:3, :3], transform[:3, 3]
    for obstacle in scene.obstacles:
        assert isinstance(obstacle, ck.CapsuleObstacle)
        out.add_capsule(
            r @ np.array(obstacle.p0) + t,
            r @ np.array(obstacle.p1) + t,
            obstacle.radius,
            obstacle.name,
        )
    return out


@pytest.mark.parametrize("polyline", [False, True])
def test_row_reach_matches_a_checker_per_stop(polyline: bool) -> None:
    """The table (a checker per segment, the arm on a prismatic joint) against stop by stop."""
    row, rail = ck.rail_row(8, seed=2)
    if polyline:  # the line split in two, then bent a little: frames per segment
        half = rail.length / 2
        rail = ck.Rail(np.array([[0.0, -half, 0.0], [0.0, 0.1, 0.0], [0.05, half, 0.02]]))
    stops = np.linspace(rail.s_min, rail.s_max, 17)
    table = ck.row_reach(
        ARM, rail, row.fruit_centers, stops=stops, scene=row.scene, names=row.fruit_names
    )
    assert table.status.shape == (8, 17) and table.reachable.any()
    for j, s in enumerate(stops):
        inverse = np.linalg.inv(rail.base_to_greenhouse(s))
        checker = ck.CollisionChecker(ARM, _moved(row.scene, inverse))
        local = row.fruit_centers @ inverse[:3, :3].T + inverse[:3, 3]
        alone = ck.graspable(
            ARM, local, checker=checker, touches=list(row.fruit_names), home=table.home
        )
        np.testing.assert_array_equal(table.status[:, j], alone.status, err_msg=f"stop {j}")
    # Cycle times: finite and positive exactly where reachable; the pairs' grasps reach the fruit.
    assert np.array_equal(np.isfinite(table.cycle_time), table.reachable)
    assert (table.cycle_time[table.reachable] > 0).all()
    for (i, j), q in zip(table.pairs, table.q_grasp, strict=True):
        tool = rail.tool_to_greenhouse(ARM, float(table.stops[j]), q)
        np.testing.assert_allclose(tool[:3, 3], row.fruit_centers[i], atol=1e-9)


def test_the_cycle_estimate_is_the_planned_cycle() -> None:
    row, rail = ck.rail_row(4, seed=3)
    table = ck.row_reach(ARM, rail, row.fruit_centers, spacing=0.2)
    i, j = table.pairs[len(table.pairs) // 2]
    k = table.pair_index(int(i), int(j))
    home = tuple(table.home)
    grasp = tuple(float(v) for v in table.q_grasp[k])
    cycle = ck.plan_cycle(
        ARM,
        [
            ck.Waypoint("home", q=home),
            ck.Waypoint("grasp", q=grasp, approach=0.1),
            ck.Waypoint("cut", q=grasp, duration=0.5, retreat=0.1),
            ck.Waypoint("home", q=home),
        ],
        law="time-optimal",
    )
    # The estimate prices the lines by their joint travel: within 5 % and 4 clock periods.
    assert cycle.duration == pytest.approx(table.cycle_time[i, j], rel=0.05, abs=0.04)


def test_the_table_reads_well_and_lists_reasons() -> None:
    row, rail = ck.rail_row(12, seed=1, overhang=-0.9)  # the rail is shorter than the row
    fruit = np.vstack([row.fruit_centers[:6], [[3.0, 0.0, 0.5]]])  # and one far from it
    table = ck.row_reach(ARM, rail, fruit, spacing=0.1)
    reasons = table.unreachable()
    assert 6 in reasons and "out of reach" in reasons[6]
    assert any("beyond the rail" in why for why in reasons.values())
    assert "fruit x" in repr(table) and "out_of_reach" in table.summary()
    assert table.to_numpy().shape == (7, table.stops.size)
    assert table.stops_reaching[6] == 0
    with pytest.raises(ck.InvalidArgumentError):
        table.pair_index(6, 0)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"fruit": np.zeros((0, 3))}, "fruit"),
        ({"fruit": [[np.nan, 0.0, 0.5]]}, "fruit"),
        ({"fruit": [0.7, 0.0, 0.5]}, "fruit"),
        ({"stops": [99.0]}, "stops"),
        ({"names": ["nope"]}, "names"),
        ({"directions": [[0.0, 0.0, 0.0]]}, "directions"),
        ({"law": "fast"}, "law"),
        ({"approach": -0.1}, "approach"),
        ({"step": 1e-7}, "step"),
    ],
)
def test_bad_input(kwargs: dict[str, object], argument: str) -> None:
    rail = ck.Rail.line((0.0, -1.0, 0.0), (0.0, 1.0, 0.0))
    options: dict[str, object] = {"fruit": [[0.7, 0.0, 0.5]], "spacing": 0.5, **kwargs}
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.row_reach(ARM, rail, **options)  # type: ignore[arg-type]
    assert info.value.argument == argument


def test_a_home_outside_the_limits_is_refused() -> None:
    rail = ck.Rail.line((0.0, -1.0, 0.0), (0.0, 1.0, 0.0))
    with pytest.raises(ck.JointLimitError, match="home"):
        ck.row_reach(ARM, rail, [[0.7, 0.0, 0.5]], home=[9.0, 0.0, 0.0, 0.0])


def test_any_arm_and_odd_arrays() -> None:
    row, rail = ck.rail_row(4, seed=1)
    plain = ck.Arm(ARM.dh)  # the same geometry through the numerical IK, no pitch
    table = ck.row_reach(plain, rail, row.fruit_centers, spacing=0.3)
    assert table.reachable.any() and table.q_grasp.shape[1] == 4
    odd = np.asfortranarray(row.fruit_centers.astype(np.float32))
    a = ck.row_reach(ARM, rail, odd, spacing=0.3)
    b = ck.row_reach(
        ARM, rail, row.fruit_centers.astype(np.float32).astype(np.float64), spacing=0.3
    )
    np.testing.assert_array_equal(a.status, b.status)
    huge = ck.graspable(ARM, [PAPER], directions=[[1e300, 3e299, 0.0]])  # normalised, no overflow
    assert huge.ok.all()
    with pytest.raises(ck.InvalidArgumentError, match="fruit x stops"):
        ck.row_reach(ARM, rail, np.zeros((100_000, 3)), spacing=0.001)


def test_a_polyline_rail_whose_limits_start_inside_a_segment() -> None:
    row, _ = ck.rail_row(6, seed=2)
    rail = ck.Rail(
        np.array([[0.0, -2.0, 0.0], [0.0, 0.0, 0.0], [0.1, 2.0, 0.0]]), s_min=0.8, s_max=3.5
    )
    stops = np.linspace(0.8, 3.5, 10)
    table = ck.row_reach(
        ARM, rail, row.fruit_centers, stops=stops, scene=row.scene, names=row.fruit_names
    )
    for j, s in enumerate(stops):
        inverse = np.linalg.inv(rail.base_to_greenhouse(s))
        checker = ck.CollisionChecker(ARM, _moved(row.scene, inverse))
        local = row.fruit_centers @ inverse[:3, :3].T + inverse[:3, 3]
        alone = ck.graspable(
            ARM, local, checker=checker, touches=list(row.fruit_names), home=table.home
        )
        np.testing.assert_array_equal(table.status[:, j], alone.status)


def test_tables_built_on_threads_at_once_are_the_same() -> None:
    import threading

    row, rail = ck.rail_row(20, seed=3)
    kwargs = {"scene": row.scene, "names": row.fruit_names, "spacing": 0.1}
    reference = ck.row_reach(ARM, rail, row.fruit_centers, **kwargs)  # type: ignore[arg-type]
    out: list[ck.RowReach] = []

    def run() -> None:
        out.append(ck.row_reach(ARM, rail, row.fruit_centers, **kwargs))  # type: ignore[arg-type]

    threads = [threading.Thread(target=run) for _ in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(out) == 3
    for table in out:
        np.testing.assert_array_equal(table.status, reference.status)
        np.testing.assert_array_equal(table.cycle_time, reference.cycle_time)
