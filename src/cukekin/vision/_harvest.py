"""The harvest cycle's approach with the camera: open loop to a pre-grasp, then servo the rest.

The paper's flow takes the fruit's position from vision, solves the IK and
streams a cycloidal move: open loop, so the tool ends where the arm's errors
put it (10-20 mm off). Here the open-loop move stops ``approach`` short of the
fruit along the approach axis, and the visual servo closes the last
centimetres on what the camera sees.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_int, as_vector, describe, frozen_copy
from ..motion import HarvestCycle, Waypoint, approach_axis, plan_cycle
from ._features import ServoMode
from ._localise import locate_fruit
from ._loop import MAX_CYCLES, ServoRun, run_servo
from ._scenario import VisionScenario
from ._simulate import JointPlant

__all__ = ["HOLD_CYCLES", "VisionHarvest", "harvest_with_vision", "open_loop_approach"]

HOLD_CYCLES = 20
"""Cycles the last set-point of the open-loop move is held, for the joints to settle."""


@dataclass(frozen=True, eq=False)
class VisionHarvest:
    """An approach: the open-loop move (with its hold), then the servo.

    Attributes:
        move: The open-loop move to the pre-grasp, on the clock.
        move_error: The tool error during the move and hold [m], ``(K,)``
            (the real grasp point's distance from the fruit).
        servo: The closed loop from there (None for an open-loop approach).
        fruit_estimate: Where vision put the fruit before the move [m], ``(3,)``.
    """

    move: HarvestCycle
    move_error: FloatArray
    servo: ServoRun | None
    fruit_estimate: FloatArray

    def __post_init__(self) -> None:
        if not isinstance(self.move, HarvestCycle):
            raise InvalidArgumentError("move", "a HarvestCycle", describe(self.move))
        if self.servo is not None and not isinstance(self.servo, ServoRun):
            raise InvalidArgumentError("servo", "a ServoRun or None", describe(self.servo))
        errors = as_float_array(self.move_error, "move_error", expected="tool errors (K,) [m]")
        if errors.ndim != 1:
            raise ShapeError("move_error", "tool errors (K,) [m]", f"shape {errors.shape}")
        object.__setattr__(self, "move_error", frozen_copy(errors))
        object.__setattr__(
            self, "fruit_estimate", as_vector(self.fruit_estimate, "fruit_estimate", 3)
        )

    @property
    def tool_error(self) -> FloatArray:
        """The tool error over every cycle, move then servo [m]."""
        if self.servo is None:
            return np.array(self.move_error)
        return np.concatenate([self.move_error, self.servo.tool_error])

    @property
    def final_error(self) -> float:
        """The tool error at the end [m]."""
        return float(self.tool_error[-1])


def open_loop_approach(
    scenario: VisionScenario, q_home: ArrayLike, target: ArrayLike, *, pitch: float = 0.0
) -> tuple[HarvestCycle, FloatArray, JointPlant]:
    """Plan the move from ``q_home`` to ``target`` and run it open loop through the joints.

    Args:
        scenario: The world and the joints.
        q_home: Where the arm rests [rad], ``(n,)``.
        target: The tool target [m], 3 values.
        pitch: The cucumber arm's wrist pitch [rad].

    Returns:
        ``(move, tool_error, plant)``: the planned move, the tool error after
        each of its cycles and of the hold [m], and the joints where it left them.
    """
    if not isinstance(scenario, VisionScenario):
        raise InvalidArgumentError("scenario", "a VisionScenario", describe(scenario))
    arm = scenario.mounted.arm
    start = arm.require_within_limits(q_home, "q_home")
    if start.shape != (arm.n,):
        raise ShapeError("q_home", f"one configuration ({arm.n},)", f"shape {start.shape}")
    point = as_vector(target, "target", 3)
    pitch = as_float(pitch, "pitch", minimum=-np.pi, maximum=np.pi, unit="rad")
    move = plan_cycle(
        arm,
        [
            Waypoint("home", q=tuple(start)),
            Waypoint("pre-grasp", position=tuple(point), pitch=pitch),
        ],
    )
    plant = scenario.plant(start)
    errors = []
    rows = np.vstack([move.q[1:], np.repeat(move.q[-1:], HOLD_CYCLES, axis=0)])
    for k, row in enumerate(rows):
        plant.advance(row, move.period)
        errors.append(
            scenario.world.tool_error(plant.q, scenario.grasp_point, (k + 1) * move.period)
        )
    return move, np.array(errors), plant


def harvest_with_vision(
    scenario: VisionScenario,
    q_home: ArrayLike,
    *,
    mode: ServoMode = "pbvs",
    approach: float = 0.05,
    closed_loop: bool = True,
    max_cycles: int = 1000,
    fruit_estimate: ArrayLike | None = None,
) -> VisionHarvest:
    """Approach the fruit: open loop to ``approach`` short of it, then servo onto it.

    Args:
        scenario: The world, the camera model and the joints.
        q_home: Where the arm starts, at rest [rad] (the fruit in view there
            unless ``fruit_estimate`` is given).
        mode: ``"pbvs"`` or ``"ibvs"``.
        approach: How far short of the fruit the open-loop move stops [m], 0 to 0.3
            (0 with ``closed_loop=False``: the paper's open-loop grasp).
        closed_loop: Servo after the move (False: the open-loop approach alone).
        max_cycles: Most servo cycles.
        fruit_estimate: Where the fruit is [m]; None: located from ``q_home``
            with the camera model (pixel and depth).

    Returns:
        A :class:`VisionHarvest`.

    Raises:
        InvalidArgumentError: the fruit is not in view from ``q_home`` (and no
            estimate was given), or a bad argument.
        UnreachableTarget: the pre-grasp point is out of the arm's reach.
    """
    if not isinstance(mode, str) or mode not in ("pbvs", "ibvs"):
        raise InvalidArgumentError("mode", "'pbvs' or 'ibvs'", describe(mode))
    short = as_float(approach, "approach", minimum=0.0, maximum=0.3, unit="m")
    cycles = as_int(max_cycles, "max_cycles", minimum=1, maximum=MAX_CYCLES)
    if not isinstance(scenario, VisionScenario):
        raise InvalidArgumentError("scenario", "a VisionScenario", describe(scenario))
    if not isinstance(closed_loop, (bool, np.bool_)):
        raise InvalidArgumentError("closed_loop", "True or False", describe(closed_loop))
    arm = scenario.mounted.arm
    home = arm.require_within_limits(q_home, "q_home")
    if home.shape != (arm.n,):
        raise ShapeError("q_home", f"one configuration ({arm.n},)", f"shape {home.shape}")
    if fruit_estimate is None:
        seen = scenario.world.observe(home)
        if seen is None:
            raise InvalidArgumentError(
                "q_home",
                "a pose from which the camera sees the fruit (or give fruit_estimate)",
                "the fruit out of view",
            )
        estimate = locate_fruit(scenario.mounted, home, seen.pixel, seen.depth).position
    else:
        estimate = as_vector(fruit_estimate, "fruit_estimate", 3)
    axis = approach_axis(arm, np.asarray(arm.ik(estimate, strict=True).q))
    move, error, plant = open_loop_approach(scenario, home, estimate - short * axis)
    run = None
    if closed_loop:
        servo = scenario.servo(mode)
        t0 = len(error) * move.period
        run = run_servo(
            servo,
            scenario.world,
            plant,
            scenario.goal(servo),
            grasp_point=scenario.grasp_point,
            max_cycles=cycles,
            t0=t0,
        )
    return VisionHarvest(move, error, run, estimate)
