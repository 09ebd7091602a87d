"""The harvest cycle: waypoints at rest, continuous q and dq, limits met."""

from __future__ import annotations

import math

import numpy as np
import pytest

import cukekin as ck

HOME = (0.0, 0.8, -1.2, 0.4)


def _cycle(arm: ck.CucumberArm) -> ck.HarvestCycle:
    return ck.plan_cycle(
        arm,
        [
            ck.Waypoint("home", q=HOME),
            ck.Waypoint("pre-grasp", position=(0.60, 0.20, 0.67)),
            ck.Waypoint("grasp", position=(0.70, 0.20, 0.67)),
            ck.Waypoint("cut", position=(0.70, 0.20, 0.67), duration=0.5),
            ck.Waypoint("retreat", position=(0.60, 0.20, 0.67)),
            ck.Waypoint("drop", q=(-1.2, 0.6, -0.9, 0.3)),
            ck.Waypoint("home", q=HOME),
        ],
        vmax=0.5,
        amax=1.0,
    )


def test_waypoints_are_reached_at_rest_on_the_clock(arm: ck.CucumberArm) -> None:
    cycle = _cycle(arm)
    traj = cycle.trajectory
    np.testing.assert_allclose(np.diff(traj.t), 0.01, atol=1e-12)
    for k, when in enumerate(cycle.arrival_times):
        i = round(when / 0.01)
        np.testing.assert_array_equal(traj.q[i], cycle.q_waypoints[k])
        np.testing.assert_array_equal(traj.dq[i], 0.0)
    grasp = cycle.q_waypoints[cycle.names.index("grasp")]
    np.testing.assert_allclose(arm.tool_position(grasp), [0.7, 0.2, 0.67], atol=1e-12)
    assert cycle.sample_index("grasp") == round(cycle.arrival_times[2] / 0.01)


def test_continuity_and_limits(arm: ck.CucumberArm) -> None:
    traj = _cycle(arm).trajectory
    # q and dq continuous: sample-to-sample steps bounded by the limits
    assert np.abs(np.diff(traj.q, axis=0)).max() <= 0.5 * 0.01 * (1 + 1e-9)
    assert np.abs(np.diff(traj.dq, axis=0)).max() <= 1.0 * 0.01 * (1 + 1e-9)
    check = ck.check_limits(traj, vmax=0.5, amax=1.0, lower=arm.dh.lower, upper=arm.dh.upper)
    assert check.ok
    assert check.velocity_ratio.max() == pytest.approx(1.0, abs=1e-3)  # timed by the limits


def test_hold_segment(arm: ck.CucumberArm) -> None:
    cycle = _cycle(arm)
    k = cycle.names.index("cut")
    lo, hi = (round(cycle.arrival_times[i] / 0.01) for i in (k - 1, k))
    assert hi - lo == 50
    np.testing.assert_array_equal(np.ptp(cycle.trajectory.q[lo : hi + 1], axis=0), 0.0)


def test_errors(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.UnreachableTarget):
        ck.plan_cycle(arm, [ck.Waypoint("a", q=HOME), ck.Waypoint("b", position=(2.0, 0, 0))])
    with pytest.raises(ck.JointLimitError) as info:
        ck.plan_cycle(arm, [ck.Waypoint("a", q=HOME), ck.Waypoint("b", q=(0, -0.5, 0, 0))])
    assert info.value.joint == "shoulder"
    with pytest.raises(ck.InvalidArgumentError, match="waypoints"):
        ck.plan_cycle(arm, [ck.Waypoint("a", q=HOME)])
    with pytest.raises(ck.InvalidArgumentError, match="q"):
        ck.Waypoint("a")
    with pytest.raises(ck.InvalidArgumentError, match="q"):
        ck.Waypoint("a", q=HOME, position=(0.5, 0, 0.5))
    with pytest.raises(ck.InvalidArgumentError, match="duration"):
        ck.Waypoint("a", q=HOME, duration=0.0)
    with pytest.raises(ck.InvalidArgumentError, match="vmax"):
        ck.plan_cycle(
            arm, [ck.Waypoint("a", q=HOME), ck.Waypoint("b", q=(0.1, 0.8, -1.2, 0.4))], vmax=-1.0
        )
    with pytest.raises(ck.InvalidArgumentError, match="name"):
        _cycle(arm).sample_index("lunch")
    assert math.isfinite(_cycle(arm).duration)
