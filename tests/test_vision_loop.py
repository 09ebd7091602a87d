"""The closed loop: the paper's open-loop error, and the servo taking it below 1 mm."""

from __future__ import annotations

import math

import numpy as np
import pytest

import cukekin as ck
from cukekin.vision import (
    JointPlant,
    MountedCamera,
    RateLimits,
    ServoStatus,
    VisionWorld,
    VisualServo,
    default_camera,
    default_mount,
    open_loop_approach,
    paper_scenario,
    run_servo,
)
from cukekin.vision._scenario import FRUIT

CYCLES_TO_1MM = 200
"""The stated bound: from 50 mm short of the fruit, below 1 mm within 200 cycles of 10 ms (2 s)."""
HOME = np.array([0.0, 0.8, -1.2, 0.4])


def _approach_axis(arm: ck.Arm) -> np.ndarray:
    return ck.approach_axis(arm, np.asarray(arm.ik(FRUIT).q))


def _pregrasp(scenario: ck.VisionScenario, short: float = 0.05):  # type: ignore[no-untyped-def]
    target = np.array(FRUIT) - short * _approach_axis(scenario.mounted.arm)
    return open_loop_approach(scenario, HOME, target)


def _check_limits(run: ck.ServoRun, start: np.ndarray) -> None:
    arm, h = ck.CucumberArm(), run.period
    rows = np.vstack([start, start, run.setpoints])
    assert (rows >= arm.lower).all() and (rows <= arm.upper).all()
    assert (np.abs(np.diff(rows, axis=0)) <= arm.velocity_limit * h * (1 + 1e-9)).all()
    assert (np.abs(np.diff(rows, n=2, axis=0)) <= arm.acceleration_limit * h * h * (1 + 1e-9)).all()
    np.testing.assert_allclose(rows[-1], rows[-2], atol=1e-12)  # it ends at rest


def test_the_paper_open_loop_error_is_reproduced() -> None:
    scenario = paper_scenario()
    _, error, plant = open_loop_approach(scenario, HOME, FRUIT)
    assert 10e-3 <= error[-1] <= 20e-3, error[-1]
    # from joint errors of 0-1 deg: the dead bands and the real arm's sag and geometry
    joint_error = np.degrees(np.abs(plant.q - plant.setpoint))
    assert (joint_error <= 1.0).all()


@pytest.mark.parametrize("mode", ["pbvs", "ibvs"])
@pytest.mark.parametrize(
    "hand_eye_error", [(0.0, 0.0), (3e-3, math.radians(2.0)), (8e-3, math.radians(5.0))]
)
def test_the_loop_takes_the_error_below_1mm(mode: str, hand_eye_error: tuple[float, float]) -> None:
    scenario = paper_scenario(hand_eye_error=hand_eye_error)
    _, before, plant = _pregrasp(scenario)
    start = plant.setpoint
    servo = scenario.servo(mode)  # type: ignore[arg-type]
    run = run_servo(servo, scenario.world, plant, scenario.goal(servo))
    assert run.status is ServoStatus.CONVERGED
    cycles = run.cycles_to(1e-3)
    assert cycles is not None and cycles <= CYCLES_TO_1MM, (cycles, run.final_error)
    assert run.final_error < 1e-3
    assert before[-1] > 40e-3  # it really servoed the last 5 cm
    _check_limits(run, start)


def test_a_goal_from_the_hand_eye_model_lands_off_by_its_error() -> None:
    """Why the goal is taught: computed through a hand-eye model 3 mm off, the tool ends so."""
    scenario = paper_scenario(hand_eye_error=(3e-3, 0.0))
    _, _, plant = _pregrasp(scenario)
    servo = scenario.servo("pbvs")
    x = scenario.mounted.transform_camera_to_tool
    computed = x[:3, :3].T @ (
        scenario.grasp_point - x[:3, 3]
    )  # the grasp point in the model camera
    run = run_servo(servo, scenario.world, plant, computed)
    assert run.status is ServoStatus.CONVERGED
    assert 2e-3 < run.final_error < 4e-3


def test_the_fruit_leaving_the_image_stops_within_the_limits() -> None:
    scenario = paper_scenario(
        fruit_velocity=(0.0, 0.0, -0.4)
    )  # the plant swings the fruit down fast
    _, _, plant = _pregrasp(scenario)
    start = plant.setpoint
    servo = scenario.servo("pbvs")
    run = run_servo(servo, scenario.world, plant, scenario.goal(servo))
    assert run.status is ServoStatus.FRUIT_LOST
    assert run.servo_cycles < len(run.setpoints)  # a stop ramp followed
    assert np.isnan(run.estimated_error[run.servo_cycles :]).all()
    _check_limits(run, start)


def test_max_cycles_ends_with_a_ramp() -> None:
    scenario = paper_scenario()
    _, _, plant = _pregrasp(scenario)
    start = plant.setpoint
    servo = scenario.servo("ibvs")
    run = run_servo(servo, scenario.world, plant, scenario.goal(servo), max_cycles=10)
    assert run.status is ServoStatus.MAX_CYCLES and run.servo_cycles == 10
    _check_limits(run, start)


def test_a_singular_start_stops_without_moving() -> None:
    arm = ck.CucumberArm()
    straight = np.array([0.0, 0.3, 0.0, -0.3])
    mount = default_mount(arm, straight)
    mounted = MountedCamera(default_camera(), arm, mount)
    pose = mounted.pose(straight)
    world = VisionWorld(default_camera(), arm, mount, pose[:3, :3] @ [0.0, 0.02, 0.2] + pose[:3, 3])
    run = run_servo(
        VisualServo(mounted, damping=0.0), world, JointPlant(straight), [0.0, 0.02, 0.15]
    )
    assert run.status is ServoStatus.SINGULAR and run.servo_cycles == 0 and len(run.setpoints) == 0


def test_any_arm_servos_too() -> None:
    from tests.robots import robot_arm

    ur5 = robot_arm("ur5")
    q = np.array([0.3, -1.2, 1.4, -0.8, 1.2, 0.4])
    mount = default_mount(ur5, q)
    mounted = MountedCamera(default_camera(), ur5, mount)
    pose = mounted.pose(q)
    fruit = pose[:3, :3] @ [0.01, 0.02, 0.25] + pose[:3, 3]
    world = VisionWorld(default_camera(), ur5, mount, fruit, pixel_std=0.1, depth_std=1e-4)
    servo = VisualServo(mounted, "ibvs")
    goal = servo.features(*world.teach([0.0, 0.0, 0.1]))
    limits = RateLimits.of(ur5, 0.01, vmax=1.0, amax=2.0)
    run = run_servo(servo, world, JointPlant(q), goal, grasp_point=[0.0, 0.0, 0.1], limits=limits)
    assert run.status is ServoStatus.CONVERGED and run.final_error < 1e-3


def test_run_summary_helpers() -> None:
    scenario = paper_scenario()
    _, _, plant = _pregrasp(scenario)
    servo = scenario.servo()
    run = run_servo(servo, scenario.world, plant, scenario.goal(servo))
    assert run.cycles_to(1e-9) is None
    assert run.cycles_to(1.0) == 1
    assert not run.setpoints.flags.writeable


def test_an_observation_the_servo_cannot_use_stops_by_the_ramp() -> None:
    """A depth beyond MAX_DEPTH mid-run raised out of the loop: no stop ramp, the arm moving."""
    scenario = paper_scenario()
    _, _, plant = _pregrasp(scenario)
    start = plant.setpoint
    servo = scenario.servo("pbvs")
    world = scenario.world
    calls = {"n": 0}
    real_observe = world.observe

    def observe(q: np.ndarray, t: float = 0.0) -> object:
        calls["n"] += 1
        seen = real_observe(q, t)
        return seen if calls["n"] < 30 or seen is None else seen._replace(depth=2e4)

    object.__setattr__(world, "observe", observe)
    run = run_servo(servo, world, plant, scenario.goal(servo))
    assert run.status is ServoStatus.FAILED and run.servo_cycles == 29
    assert run.servo_cycles < len(run.setpoints)  # a stop ramp followed
    _check_limits(run, start)
