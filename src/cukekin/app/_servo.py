"""``cukekin servo``: the paper's open-loop error, and the camera's closed loop taking it away."""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

from .. import (
    CucumberArm,
    ServoStatus,
    harvest_with_vision,
    look_pose,
    paper_scenario,
    run_servo_over_can,
)
from ._common import dump
from ._units import Units, number
from .demo_cycle import HOME

__all__ = ["add_servo_parser", "cmd_servo", "servo_report"]


def add_servo_parser(sub: Any, units: Units) -> None:
    """The ``servo`` subcommand's options, in ``units``."""
    servo = sub.add_parser(
        "servo",
        help="close the loop with a camera on the end-effector (simulated)",
        description=(
            "The paper's experiment 1 with its sources of error simulated (joint dead bands "
            "of 0.3-0.8 deg, PVC sag, D-H errors): the open-loop grasp from the harvest "
            "cycle's home, then the same approach stopped short of the fruit and closed by "
            "visual servoing on the 10 ms clock, with the servo's hand-eye model off by "
            "--hand-eye-error. Exit 0 when the loop ends within 1 mm, 1 otherwise."
        ),
    )
    servo.add_argument("--si", action="store_true", help="lengths in m and angles in rad")
    servo.add_argument("--json", action="store_true", help="JSON output")
    servo.add_argument("--mode", choices=("pbvs", "ibvs"), default="pbvs", help="servo law")
    servo.add_argument(
        "--hand-eye-error",
        nargs=2,
        type=float,
        metavar=("SHIFT", "TURN"),
        help=f"the hand-eye model's error [{units.length} {units.angle}] "
        f"(default {number(3e-3 * units.metre)} {number(2.0 / 180 * math.pi * units.radian)})",
    )
    servo.add_argument("--seed", type=int, default=2, help="seed of the arm's errors and noise")
    servo.add_argument(
        "--can",
        action="store_true",
        help="run the servo over the virtual CAN bus in real time (needs the can extra)",
    )


def servo_report(mode: str, shift: float, turn: float, seed: int, over_can: bool) -> dict[str, Any]:
    """Open loop and closed loop in the paper's scenario [SI units]."""
    scenario = paper_scenario(hand_eye_error=(shift, turn), seed=seed)
    arm = CucumberArm()
    home = np.array(HOME)
    estimate = harvest_with_vision(scenario, look_pose(arm), closed_loop=False).fruit_estimate
    open_loop = harvest_with_vision(
        scenario, home, approach=0.0, closed_loop=False, fruit_estimate=estimate
    )
    closed = harvest_with_vision(scenario, home, mode=mode, fruit_estimate=estimate)  # type: ignore[arg-type]
    run = closed.servo
    assert run is not None
    if over_can:  # the same servo from the move's last set-point, the joints powered up there
        from ..canbus import ServoModel

        models = [ServoModel(lag=scenario.lag, dead_band=float(b)) for b in scenario.dead_band]
        servo = scenario.servo(mode)  # type: ignore[arg-type]
        run = run_servo_over_can(
            servo, scenario.world, scenario.goal(servo), closed.move.q[-1], models=models
        )
    cycles = run.cycles_to(1e-3)
    return {
        "fruit_estimate_error": float(np.linalg.norm(estimate - scenario.world.fruit)),
        "open_loop_error": open_loop.final_error,
        "approach_error": float(closed.move_error[-1]),
        "mode": mode,
        "over_can": over_can,
        "status": run.status.value,
        "cycles_to_1mm": cycles,
        "servo_cycles": run.servo_cycles,
        "final_error": run.final_error,
        # below 1 mm is the claim; over CAN on a loaded machine the servo may still be
        # settling its last 0.5 mm (backlash in the dead bands) when max_cycles ends it
        "ok": run.status in (ServoStatus.CONVERGED, ServoStatus.MAX_CYCLES)
        and run.final_error < 1e-3,
    }


def cmd_servo(args: argparse.Namespace, units: Units) -> int:
    """Open loop against closed loop, printed in the active units."""
    shift, turn = 3e-3, math.radians(2.0)
    if args.hand_eye_error is not None:
        shift = args.hand_eye_error[0] / units.metre
        turn = args.hand_eye_error[1] / units.radian
    report = servo_report(args.mode, shift, turn, args.seed, args.can)
    if args.json:
        dump(report)
        return 0 if report["ok"] else 1
    mm = units.length_text
    cycles = report["cycles_to_1mm"]
    print(f"fruit located from the look pose {mm(report['fruit_estimate_error'])} off")
    print(f"open loop  (home -> fruit, the paper's flow): tool {mm(report['open_loop_error'])} off")
    print(
        f"closed loop (home -> 50 mm short: {mm(report['approach_error'])} off; then "
        f"{args.mode.upper()}{' over CAN' if args.can else ''}): {report['status']} after "
        f"{report['servo_cycles']} cycles of 10 ms, tool {mm(report['final_error'])} off"
    )
    print(
        "  below 1 mm from cycle "
        + (str(cycles) if cycles is not None else "never")
        + f"; hand-eye model off by {mm(shift)} and {units.angle_text(turn)}"
    )
    return 0 if report["ok"] else 1
