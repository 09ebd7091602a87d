"""The closed loop through the CAN link: streamer, simulated joint controllers, real time."""

from __future__ import annotations

import math

import numpy as np
import pytest

import cukekin as ck
from cukekin.vision import ServoStatus, open_loop_approach, paper_scenario, run_servo_over_can
from cukekin.vision._scenario import DEAD_BANDS, FRUIT

pytest.importorskip("can")

HOME = np.array([0.0, 0.8, -1.2, 0.4])


def test_the_loop_over_can_takes_the_error_below_1mm(channel: str) -> None:
    from cukekin.canbus import ServoModel

    scenario = paper_scenario()
    arm = scenario.mounted.arm
    axis = ck.approach_axis(arm, np.asarray(arm.ik(FRUIT).q))
    _, _, plant = open_loop_approach(scenario, HOME, np.array(FRUIT) - 0.05 * axis)
    start = plant.setpoint  # the simulated joints power up there, at rest
    models = [ServoModel(lag=0.04, dead_band=b, noise_std=math.radians(0.05)) for b in DEAD_BANDS]
    servo = scenario.servo("pbvs")
    run = run_servo_over_can(
        servo,
        scenario.world,
        scenario.goal(servo),
        start,
        models=models,
        channel=channel,
        max_cycles=600,
    )
    # Real time on a loaded machine: near the goal a joint that must reverse winds its
    # set-point through its dead band (backlash) and the error can rest at 0.5-0.8 mm for
    # a second or more, above the servo's 0.5 mm tolerance but below 1 mm.
    assert run.status in (ServoStatus.CONVERGED, ServoStatus.MAX_CYCLES), run.status
    assert run.final_error < 1e-3
    cycles = run.cycles_to(1e-3)
    assert cycles is not None and cycles <= 300
    rows = np.vstack([start, start, run.setpoints])  # the streamer checked these; so do we
    h = run.period
    assert (np.abs(np.diff(rows, axis=0)) <= arm.velocity_limit * h * (1 + 1e-6)).all()
    assert (np.abs(np.diff(rows, n=2, axis=0)) <= arm.acceleration_limit * h * h * (1 + 1e-6)).all()


def test_the_loop_over_can_needs_four_joints() -> None:
    from cukekin.vision import MountedCamera, VisualServo, default_camera
    from tests.robots import robot_arm

    ur5 = robot_arm("ur5")
    servo = VisualServo(MountedCamera(default_camera(), ur5, np.eye(4)))
    scenario = paper_scenario()
    with pytest.raises(ck.InvalidArgumentError, match="4 joints"):
        run_servo_over_can(servo, scenario.world, np.zeros(3), np.zeros(6))


def test_the_fruit_leaving_the_image_over_can_ramps_down(channel: str) -> None:
    scenario = paper_scenario(fruit_velocity=(0.0, 0.0, -0.4))
    arm = scenario.mounted.arm
    axis = ck.approach_axis(arm, np.asarray(arm.ik(FRUIT).q))
    _, _, plant = open_loop_approach(scenario, HOME, np.array(FRUIT) - 0.05 * axis)
    start = plant.setpoint
    servo = scenario.servo("ibvs")
    run = run_servo_over_can(servo, scenario.world, scenario.goal(servo), start, channel=channel)
    assert run.status is ServoStatus.FRUIT_LOST
    assert run.servo_cycles < len(run.setpoints)  # the stop ramp went out as frames
    rows = np.vstack([start, start, run.setpoints])
    h = run.period
    assert (np.abs(np.diff(rows, n=2, axis=0)) <= arm.acceleration_limit * h * h * (1 + 1e-6)).all()
    np.testing.assert_allclose(rows[-1], rows[-2], atol=1e-12)  # at rest
