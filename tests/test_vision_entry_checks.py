"""Entry checks of cukekin.vision that the fuzz table (tests/fuzz_cases.py) found missing.

Each call below leaked a raw numpy/Python error, accepted junk into a result,
or ran without bound before its argument was checked at entry.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest

import cukekin as ck

ARM = ck.CucumberArm()
SCENARIO = ck.paper_scenario()
Q = ck.look_pose(ARM)
SERVO = SCENARIO.servo()
GOAL = SCENARIO.goal(SERVO)


@pytest.mark.parametrize(
    ("call", "argument"),
    [
        (lambda: ck.VisualServo(SCENARIO.mounted, np.array(["pbvs", "ibvs"])), "mode"),  # type: ignore[arg-type]
        (lambda: ck.interaction_matrix("ibvs", [0.1, 0.2]), "point_camera"),
        (lambda: ck.interaction_matrix("ibvs", [0.1, 0.2, -1.0]), "point_camera"),
        (lambda: ck.camera_jacobian(None, Q), "mounted"),  # type: ignore[arg-type]
        (lambda: ck.default_mount(ARM, Q, back=object()), "back"),  # type: ignore[arg-type]
        (lambda: ck.default_mount(None, Q), "arm"),  # type: ignore[arg-type]
        (lambda: ck.look_pose(None), "arm"),  # type: ignore[arg-type]
        (lambda: ck.paper_scenario(fruit=[[0.1, 0.2], [0.3]]), "fruit"),
        (lambda: ck.calibrate_hand_eye(np.eye(4)[None], np.eye(4)[None], method=[1]), "method"),  # type: ignore[arg-type]
        (lambda: ck.locate_fruit(None, Q, (320, 240), 0.3), "mounted"),  # type: ignore[arg-type]
        (lambda: ck.FruitEstimate(np.zeros(3), np.full((3, 3), "x")), "covariance"),
        (lambda: ck.VisionScenario(None, SCENARIO.mounted, np.zeros(4)), "world"),  # type: ignore[arg-type]
        (lambda: SCENARIO.world.observe(Q, 2**1100), "t"),
    ],
)
def test_a_bad_argument_is_named(call: Any, argument: str) -> None:
    with pytest.raises(ck.CukekinError, match=argument):
        call()


def test_run_servo_checks_its_arguments_before_running() -> None:
    plant = SCENARIO.plant(Q)
    with pytest.raises(ck.InvalidArgumentError, match="t0"):
        ck.run_servo(SERVO, SCENARIO.world, plant, GOAL, t0=2**1100, max_cycles=2)
    with pytest.raises(ck.InvalidArgumentError, match="max_cycles"):  # no run without end
        ck.run_servo(SERVO, SCENARIO.world, plant, GOAL, max_cycles=2**63)
    with pytest.raises(ck.InvalidArgumentError, match="grasp_point"):
        ck.run_servo(SERVO, SCENARIO.world, plant, GOAL, grasp_point=(1e300, 0, 0), max_cycles=2)


def test_results_refuse_junk() -> None:
    run = ck.run_servo(SERVO, SCENARIO.world, SCENARIO.plant(Q), GOAL, max_cycles=2)
    with pytest.raises(ck.CukekinError, match="setpoints"):
        dataclasses.replace(run, setpoints=np.array([["a"]]))
    with pytest.raises(ck.CukekinError, match="servo_cycles"):
        dataclasses.replace(run, servo_cycles=10**6)
    cal = ck.calibrate_hand_eye(*_hand_eye())
    with pytest.raises(ck.CukekinError, match="transform"):
        dataclasses.replace(cal, transform=np.full((4, 4), np.nan))


def _hand_eye() -> tuple[np.ndarray, np.ndarray]:
    from tests.vision_cases import hand_eye_case

    case = hand_eye_case(0, n=6)
    return case["tools"], case["targets"]
