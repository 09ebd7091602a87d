"""The closed loop on the 10 ms clock: look, command a set-point within the limits, repeat.

Each cycle the camera reports the fruit (or that it is out of view), the
servo asks for joint rates, :class:`~cukekin.vision.RateLimits` turns them into the
next set-point, and the joints follow it. The loop ends with a stop ramp
within the limits: when the servo has converged, when the fruit leaves the
image, at a singular configuration, when an observation cannot be used (a
depth beyond ``MAX_DEPTH``, say: ``FAILED``), or after ``max_cycles``.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from .._errors import CukekinError, InvalidArgumentError, NonFiniteError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_int, as_vector, describe, frozen_copy
from ..motion import CAN_PERIOD
from ._errors import SingularInteractionError
from ._limits import RateLimits
from ._servo import VisualServo, check_goal
from ._simulate import JointPlant, Observation, VisionWorld

__all__ = ["MAX_CYCLES", "ServoController", "ServoRun", "ServoStatus", "run_servo"]

MAX_CYCLES = 1_000_000
"""Most cycles a servo run may be given (10 000 s, nearly 3 h, on the 10 ms clock)."""
SETTLE_CYCLES = 5
"""Cycles the estimated error must stay under the servo's tolerance to count as converged."""


def check_grasp_point(value: ArrayLike) -> FloatArray:
    """A grasp point in the tool frame: 3 finite values within 10 m [m], ``(3,)``."""
    point = as_vector(value, "grasp_point", 3)
    if not (np.abs(point) <= 10.0).all():
        raise InvalidArgumentError(
            "grasp_point", "a point within 10 m of the tool [m]", describe(value)
        )
    return point


class ServoStatus(enum.Enum):
    """How a servo run ended (every end is a stop ramp within the limits)."""

    CONVERGED = "converged"
    FRUIT_LOST = "fruit lost"
    SINGULAR = "singular"
    MAX_CYCLES = "max cycles"
    FAILED = "failed"
    """The camera's report could not be used (a depth or pixel out of range): stopped."""


@dataclass(frozen=True, eq=False)
class ServoRun:
    """A closed-loop run, one row per 10 ms cycle (the stop ramp included).

    Attributes:
        status: How it ended.
        setpoints: The set-points sent [rad], ``(K, n)``.
        q: The joints' angles after each cycle [rad], ``(K, n)``.
        estimated_error: The servo's own estimate of the fruit's distance from
            its goal [m], ``(K,)`` (NaN on the ramp's cycles, without a view).
        tool_error: The truth (the simulation's): the real grasp point's
            distance from the fruit [m], ``(K,)``.
        period: The clock period [s].
        servo_cycles: Cycles before the stop ramp.
    """

    status: ServoStatus
    setpoints: FloatArray
    q: FloatArray
    estimated_error: FloatArray
    tool_error: FloatArray
    period: float
    servo_cycles: int

    def __post_init__(self) -> None:
        if not isinstance(self.status, ServoStatus):
            raise InvalidArgumentError("status", "a ServoStatus", describe(self.status))
        rows = as_float_array(self.setpoints, "setpoints", expected="set-points (K, n) [rad]")
        if rows.ndim != 2:
            raise ShapeError("setpoints", "set-points (K, n) [rad]", f"shape {rows.shape}")
        for name in ("setpoints", "q", "estimated_error", "tool_error"):
            want = rows.shape if name in ("setpoints", "q") else rows.shape[:1]
            value = as_float_array(getattr(self, name), name, finite=name != "estimated_error")
            if np.isinf(value).any():  # NaN in estimated_error: the ramp's cycles
                raise NonFiniteError(name, "finite errors or NaN [m]", describe(value))
            if value.shape != want:
                raise ShapeError(name, f"shape {want}", f"shape {value.shape}")
            object.__setattr__(self, name, frozen_copy(value))
        period = as_float(self.period, "period", positive=True, maximum=1.0, unit="s")
        object.__setattr__(self, "period", period)
        cycles = as_int(self.servo_cycles, "servo_cycles", minimum=0, maximum=len(rows))
        object.__setattr__(self, "servo_cycles", cycles)

    def cycles_to(self, threshold: float) -> int | None:
        """The first cycle (from 1) after which the tool error stays under ``threshold`` [m]."""
        above = np.flatnonzero(~(self.tool_error < threshold))
        if not len(self.tool_error) or (len(above) and above[-1] == len(self.tool_error) - 1):
            return None
        return int(above[-1] + 2) if len(above) else 1

    @property
    def final_error(self) -> float:
        """The tool error at the end [m]."""
        return float(self.tool_error[-1])


class ServoController:
    """The loop's brain, one cycle at a time (the in-process and the CAN drivers share it).

    Args:
        servo: The control law.
        goal: Goal features ``s*``, ``(3,)``.
        limits: The limits every set-point keeps.
        q_start: Where the joints' set-point is [rad], ``(n,)``, at rest.
    """

    def __init__(
        self, servo: VisualServo, goal: ArrayLike, limits: RateLimits, q_start: ArrayLike
    ) -> None:
        if not isinstance(servo, VisualServo):
            raise InvalidArgumentError("servo", "a VisualServo", describe(servo))
        if not isinstance(limits, RateLimits):
            raise InvalidArgumentError("limits", "a RateLimits", describe(limits))
        self.servo, self.limits = servo, limits
        self.goal = check_goal(goal, servo.mode)
        arm = servo.mounted.arm
        self.q = np.array(arm.require_within_limits(q_start, "q_start"))
        if self.q.shape != (arm.n,):
            raise ShapeError("q_start", f"one configuration ({arm.n},)", f"shape {self.q.shape}")
        self.dq = np.zeros_like(self.q)
        self.status: ServoStatus | None = None
        self.failure: CukekinError | None = None
        """Why the run ended :attr:`ServoStatus.FAILED` (an observation's error)."""
        self.error = np.nan
        self._settled = 0

    def step(self, seen: Observation | None) -> FloatArray | None:
        """The next set-point from what the camera sees now, or None when the loop ends.

        When it ends, :attr:`status` says why and :meth:`ramp` gives the stop.
        """
        if self.status is not None:
            return None
        if seen is None:
            self.status = ServoStatus.FRUIT_LOST
            return None
        try:
            wanted = self.servo.rates(self.q, seen.pixel, seen.depth, self.goal)
            self.error = self.servo.position_error(
                self.servo.features(seen.pixel, seen.depth), self.goal
            )
        except SingularInteractionError:
            self.status = ServoStatus.SINGULAR
            return None
        except CukekinError as error:  # the arm is moving: stop it by the ramp, then report
            self.status, self.failure = ServoStatus.FAILED, error
            return None
        self._settled = self._settled + 1 if self.error < self.servo.tolerance else 0
        if self._settled >= SETTLE_CYCLES:
            self.status = ServoStatus.CONVERGED
            return None
        self.q, self.dq = self.limits.next_setpoint(
            self.q, self.dq, self.limits.braking(wanted, self.servo.gain)
        )
        return self.q.copy()

    def ramp(self) -> FloatArray:
        """The stop from the last set-point, ``(M, n)`` (``M = 0`` at rest); then at rest."""
        rows = self.limits.stop_ramp(self.q, self.dq)
        if len(rows):
            self.q = rows[-1].copy()
        self.dq = np.zeros_like(self.q)
        return rows


def run_servo(
    servo: VisualServo,
    world: VisionWorld,
    plant: JointPlant,
    goal: ArrayLike,
    *,
    grasp_point: ArrayLike = (0.0, 0.0, 0.0),
    limits: RateLimits | None = None,
    max_cycles: int = 1000,
    t0: float = 0.0,
) -> ServoRun:
    """Run the closed loop in process: the simulated joints, camera and fruit, on the clock.

    Args:
        servo: The control law (its camera model may be off the world's).
        world: What the camera sees.
        plant: The joints; the loop starts from their last set-point, at rest.
        goal: Goal features ``s*``, ``(3,)``.
        grasp_point: The grasp point in the tool frame [m], for ``tool_error``.
        limits: The limits of every command; the arm's on :data:`~cukekin.CAN_PERIOD` if None.
        max_cycles: Most cycles before the stop ramp, >= 1.
        t0: The world's time at the first cycle [s].

    Returns:
        A :class:`ServoRun`.
    """
    if not isinstance(world, VisionWorld):
        raise InvalidArgumentError("world", "a VisionWorld", describe(world))
    if not isinstance(plant, JointPlant):
        raise InvalidArgumentError("plant", "a JointPlant", describe(plant))
    if not isinstance(servo, VisualServo):
        raise InvalidArgumentError("servo", "a VisualServo", describe(servo))
    arm = servo.mounted.arm
    limits = RateLimits.of(arm, CAN_PERIOD) if limits is None else limits
    if not isinstance(limits, RateLimits):
        raise InvalidArgumentError("limits", "a RateLimits or None", describe(limits))
    cycles = as_int(max_cycles, "max_cycles", minimum=1, maximum=MAX_CYCLES)
    grasp_point = check_grasp_point(grasp_point)
    t0 = as_float(t0, "t0", minimum=-1e9, maximum=1e9, unit="s")
    controller = ServoController(servo, goal, limits, plant.setpoint)
    setpoints, angles, estimated, truth = [], [], [], []
    h = limits.period

    def advance(row: FloatArray, error: float) -> None:
        plant.advance(row, h)
        setpoints.append(row)
        angles.append(plant.q)
        estimated.append(error)
        truth.append(world.tool_error(plant.q, grasp_point, t0 + len(setpoints) * h))

    for k in range(cycles):
        row = controller.step(world.observe(plant.q, t0 + k * h))
        if row is None:
            break
        advance(row, controller.error)
    status = controller.status or ServoStatus.MAX_CYCLES
    servo_cycles = len(setpoints)
    for row in controller.ramp():
        advance(row, np.nan)
    n = arm.n
    return ServoRun(
        status,
        np.array(setpoints).reshape(-1, n),
        np.array(angles).reshape(-1, n),
        np.array(estimated, dtype=np.float64),
        np.array(truth, dtype=np.float64),
        h,
        servo_cycles,
    )
