"""The harvest approach with the camera: open loop to a pre-grasp, then the servo."""

from __future__ import annotations

import numpy as np
import pytest

import cukekin as ck
from cukekin.vision import ServoStatus, harvest_with_vision, look_pose, paper_scenario

ARM = ck.CucumberArm()


@pytest.mark.parametrize("mode", ["pbvs", "ibvs"])
def test_open_then_closed_loop_grasps_within_1mm(mode: str) -> None:
    scenario = paper_scenario()
    look = look_pose(ARM)
    harvest = harvest_with_vision(scenario, look, mode=mode)  # type: ignore[arg-type]
    assert harvest.servo is not None and harvest.servo.status is ServoStatus.CONVERGED
    assert harvest.final_error < 1e-3
    # the vision estimate from the look pose carries the arm's own errors (the nominal FK)
    assert 2e-3 < np.linalg.norm(harvest.fruit_estimate - scenario.world.fruit) < 30e-3
    assert len(harvest.tool_error) == len(harvest.move_error) + len(harvest.servo.tool_error)
    assert harvest.move_error[-1] > 30e-3  # the open-loop move stopped 5 cm short


def test_the_open_loop_grasp_keeps_the_paper_error() -> None:
    """From the cycle's home the open-loop grasp misses by the paper's 10-20 mm; the loop not."""
    scenario = paper_scenario()
    home = np.array([0.0, 0.8, -1.2, 0.4])
    estimate = scenario.world.fruit
    open_loop = harvest_with_vision(
        scenario, home, approach=0.0, closed_loop=False, fruit_estimate=estimate
    )
    assert open_loop.servo is None
    assert 10e-3 <= open_loop.final_error <= 20e-3
    closed = harvest_with_vision(scenario, home, fruit_estimate=estimate)
    assert closed.final_error < 1e-3
    # the error depends on the way in (each joint stops a dead band short): less from the look pose
    from_look = harvest_with_vision(
        scenario, look_pose(ARM), approach=0.0, closed_loop=False, fruit_estimate=estimate
    )
    assert 3e-3 < from_look.final_error < open_loop.final_error


def test_a_fruit_out_of_view_needs_an_estimate() -> None:
    scenario = paper_scenario()
    home = np.array([0.0, 0.8, -1.2, 0.4])
    with pytest.raises(ck.InvalidArgumentError, match="q_home"):
        harvest_with_vision(scenario, home)
    with pytest.raises(ck.InvalidArgumentError, match="approach"):
        harvest_with_vision(scenario, home, approach=-0.1)
    with pytest.raises(ck.InvalidArgumentError, match="mode"):
        harvest_with_vision(scenario, home, mode="xbvs")  # type: ignore[arg-type]
    with pytest.raises(ck.JointLimitError):
        harvest_with_vision(scenario, np.array([0.0, -1.0, 0.0, 0.0]))
