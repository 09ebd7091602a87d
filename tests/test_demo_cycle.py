"""The demo's harvest cycle in a plant row (cukekin.app.demo_cycle): clear throughout."""

from __future__ import annotations

import numpy as np

import cukekin as ck
from cukekin.app.demo_cycle import ROW_HOME, row_waypoints


def test_the_demo_cycle_among_the_plants_keeps_positive_clearance() -> None:
    arm = ck.CucumberArm()
    row = ck.plant_row()  # the demo's row
    checker = ck.CollisionChecker(arm, row.scene)
    name = "fruit1_0"  # the fruit the demo harvests (the first it can reach and leave)
    center = row.fruit_centers[row.fruit_names.index(name)]
    cycle = ck.plan_cycle(arm, row_waypoints(name, center), checker=checker)
    held = checker.without(name)
    clearance = held.clearance(cycle.trajectory.q)
    assert (clearance > 0.0).all()
    assert held.check(cycle.trajectory).ok
    np.testing.assert_array_equal(cycle.q_waypoints[0], ROW_HOME)
    np.testing.assert_allclose(arm.fk(cycle.q_waypoints[1])[:3, 3], center, atol=1e-9)
    assert ck.check_limits(cycle.trajectory, arm).ok
    # Only the grasped fruit is touched: the cycle says where (its legs' touches), and the
    # check honours it; the bare motion, without them, touches the fruit.
    assert checker.check(cycle).ok
    bare = ck.Trajectory(cycle.t, cycle.q, cycle.dq, cycle.ddq)
    assert not checker.check(bare).ok
