"""The closed loop through the CAN link: the 10 ms streamer and simulated joint controllers.

The same :class:`~cukekin.vision.ServoController` as in process, but each set-point
goes out as a SETPOINT frame from :class:`cukekin.canbus.SetpointStreamer`
(which checks every one against the joint, velocity and acceleration limits
before sending it) to four :class:`cukekin.canbus.SimulatedJoint` threads with
their dead band, lag and encoder noise, in real time. The servo runs in the
streamer's ``replan`` hook before each frame; every replan ends with the stop
ramp, so if the loop stopped replanning the joints would still come to rest
within the limits. Needs the ``can`` extra.
"""

from __future__ import annotations

import uuid
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import ArrayLike, FloatArray
from .._validate import as_int, describe
from ..motion import CAN_PERIOD
from ._limits import RateLimits
from ._loop import MAX_CYCLES, ServoController, ServoRun, ServoStatus, check_grasp_point
from ._servo import VisualServo
from ._simulate import VisionWorld

__all__ = ["run_servo_over_can"]


def run_servo_over_can(
    servo: VisualServo,
    world: VisionWorld,
    goal: ArrayLike,
    q_start: ArrayLike,
    *,
    models: Any = None,
    grasp_point: ArrayLike = (0.0, 0.0, 0.0),
    max_cycles: int = 1000,
    channel: str | None = None,
) -> ServoRun:
    """Run the closed loop over a virtual CAN bus, in real time (one frame per 10 ms).

    Args:
        servo: The control law, on a 4-joint arm (the bus has 4 joint controllers).
        world: What the camera sees; it looks at the simulated joints' true angles.
        goal: Goal features ``s*``, ``(3,)``.
        q_start: Where the joints are, at rest [rad], ``(4,)``.
        models: A :class:`cukekin.canbus.ServoModel` or four (dead band, lag,
            noise); the default model if None.
        grasp_point: The grasp point in the tool frame [m], for ``tool_error``.
        max_cycles: Most servo cycles before the stop ramp.
        channel: The virtual bus channel; a fresh one if None.

    Returns:
        A :class:`ServoRun` (one row per frame sent).

    Raises:
        MissingDependency: python-can is not installed.
        SetpointStepError, SetpointLimitError: a command broke a limit (the
            streamer refused it; never expected: the controller keeps them).
    """
    from ..canbus import SetpointStreamer, open_bus, start_simulated_joints

    if not isinstance(servo, VisualServo):
        raise InvalidArgumentError("servo", "a VisualServo", describe(servo))
    if not isinstance(world, VisionWorld):
        raise InvalidArgumentError("world", "a VisionWorld", describe(world))
    arm = servo.mounted.arm
    if arm.n != 4:
        raise InvalidArgumentError(
            "servo", "a servo of a 4-joint arm (the bus has 4 joints)", describe(arm)
        )
    cycles = as_int(max_cycles, "max_cycles", minimum=1, maximum=MAX_CYCLES)
    grasp_point = check_grasp_point(grasp_point)
    limits = RateLimits.of(arm, CAN_PERIOD)
    controller = ServoController(servo, goal, limits, q_start)
    name = channel if channel is not None else f"vision-{uuid.uuid4().hex[:8]}"
    nodes = start_simulated_joints(controller.q, models, channel=name)
    bus = open_bus("virtual", name)
    log: dict[str, list[Any]] = {"sent": [], "q": [], "estimated": [], "truth": []}
    state: dict[str, Any] = {"rows": controller.q[None].copy(), "base": 0, "servo_cycles": None}

    def physical() -> FloatArray:
        return np.array([node.angle for node in nodes])

    def tail(q: FloatArray, dq: FloatArray) -> FloatArray:
        ramp = limits.stop_ramp(q, dq)
        rest = ramp[-1:] if len(ramp) else q[None]
        return np.vstack([ramp, rest])

    def replan(k: int) -> FloatArray | None:
        if controller.status is not None:
            return None
        row = controller.step(world.observe(physical(), k * CAN_PERIOD)) if k < cycles else None
        if row is None:
            if controller.status is None:
                controller.status = ServoStatus.MAX_CYCLES
            state["servo_cycles"] = k
            rows = tail(controller.q, controller.dq)
        else:
            rows = np.vstack([row[None], tail(row, controller.dq)])
        state["rows"], state["base"] = rows, k
        return rows

    def on_frame(k: int) -> None:
        log["sent"].append(state["rows"][k - state["base"]])
        log["q"].append(physical())
        log["estimated"].append(controller.error if controller.status is None else np.nan)
        log["truth"].append(world.tool_error(log["q"][-1], grasp_point, (k + 1) * CAN_PERIOD))

    try:
        streamer = SetpointStreamer(bus, arm=arm, vmax=limits.vmax, amax=limits.amax)
        streamer.stream(controller.q[None], replan=replan, on_frame=on_frame)
    finally:
        for node in nodes:
            node.stop()
        bus.shutdown()
    sent = len(log["sent"])
    return ServoRun(
        controller.status or ServoStatus.MAX_CYCLES,
        np.array(log["sent"]).reshape(-1, 4),
        np.array(log["q"]).reshape(-1, 4),
        np.array(log["estimated"], dtype=np.float64),
        np.array(log["truth"], dtype=np.float64),
        CAN_PERIOD,
        sent if state["servo_cycles"] is None else int(state["servo_cycles"]),
    )
