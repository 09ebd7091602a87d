"""Simulated joint servo controllers: bus nodes that behave like the paper's DSPs."""

from __future__ import annotations

import contextlib
import math
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validate import as_float
from ._bus import can_module, open_bus
from ._protocol import JOINTS, Codec

__all__ = ["ServoModel", "SimulatedJoint", "start_simulated_joints"]


@dataclass(frozen=True)
class ServoModel:
    """How a simulated joint follows its set-points.

    Attributes:
        lag: First-order time constant of the servo [s].
        precision: Dead band [deg]: errors below it are not corrected, so the
            joint settles within this of its set-point (the paper's single-joint
            precision is 0 to 1 deg).
        noise: Standard deviation of the reported angle [deg].
        fault_after: Seconds after the first set-point at which the drive
            faults (it then holds and reports fault code 1); None for never.
        silent: Never answer (a dead node).
        silent_after: Stop answering this many seconds after the first
            set-point (a node that dies mid-stream); None for never.
    """

    lag: float = 0.05
    precision: float = 0.5
    noise: float = 0.0
    fault_after: float | None = None
    silent: bool = False
    silent_after: float | None = None

    def __post_init__(self) -> None:
        as_float(self.lag, "lag", nonnegative=True)
        as_float(self.precision, "precision", nonnegative=True)
        as_float(self.noise, "noise", nonnegative=True)


@dataclass
class NodeStats:
    """What a node received."""

    setpoints: int = 0
    requests: int = 0
    unknown_frames: int = 0
    malformed_frames: int = 0
    counter_gaps: int = 0


class SimulatedJoint:
    """One joint controller on a bus, in its own thread.

    It answers REPORT_REQUEST with its angle, follows the SETPOINT frames'
    angle for its joint through the :class:`ServoModel`, and answers every
    set-point with a STATUS frame. Frames it does not know, or cannot decode,
    are ignored and counted in :attr:`stats`.

    Args:
        joint: Joint index, 0 (waist) .. 3 (wrist).
        start_angle: Angle at power-up [rad].
        model: Servo behaviour.
        interface: python-can interface of its own bus connection.
        channel: Bus channel.
        seed: Seed of the measurement noise.
    """

    def __init__(
        self,
        joint: int,
        start_angle: float = 0.0,
        model: ServoModel | None = None,
        *,
        interface: str = "virtual",
        channel: str = "cukekin",
        seed: int = 0,
    ) -> None:
        self.joint = joint
        self.name = JOINTS[joint]
        self.model = model or ServoModel()
        self.angle = float(start_angle)
        self.target = float(start_angle)
        self.stats = NodeStats()
        self.fault = False
        self._codec = Codec()
        self._bus = open_bus(interface, channel)
        self._rng = np.random.default_rng(seed)
        self._stop = threading.Event()
        self._first_setpoint: float | None = None
        self._last_counter: int | None = None
        self._setpoint_counter = 0
        self._counter = 0
        self._thread = threading.Thread(target=self._run, name=f"sim-{self.name}", daemon=True)

    def start(self) -> SimulatedJoint:
        """Start the node's thread."""
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop the thread and close its bus connection."""
        self._stop.set()
        self._thread.join(timeout=2.0)
        self._bus.shutdown()

    def _silent(self, now: float) -> bool:
        model = self.model
        if model.silent:
            return True
        started = self._first_setpoint
        return (
            model.silent_after is not None
            and started is not None
            and (now - started >= model.silent_after)
        )

    def _advance(self, dt: float, now: float) -> None:
        model = self.model
        started = self._first_setpoint
        if (
            model.fault_after is not None
            and started is not None
            and now - started >= model.fault_after
        ):
            self.fault = True
        if self.fault:
            return
        error = self.target - self.angle
        if abs(error) <= math.radians(model.precision):
            return
        gain = 1.0 if model.lag == 0.0 else 1.0 - math.exp(-dt / model.lag)
        self.angle += error * gain

    def _report(self) -> None:
        can = can_module()
        noise = self._rng.normal(0.0, self.model.noise) if self.model.noise else 0.0
        data = self._codec.encode_status(
            self.joint,
            self.angle + math.radians(noise),
            setpoint_counter=self._setpoint_counter,
            ready=not self.fault,
            fault=self.fault,
            counter=self._counter,
            fault_code=1 if self.fault else 0,
        )
        self._counter += 1
        message = can.Message(
            arbitration_id=self._codec.status_ids[self.joint], data=data, is_extended_id=False
        )
        # A real node would retry; the monitor notices the silence.
        with contextlib.suppress(can.CanError):
            self._bus.send(message)

    def _handle(self, message: Any, now: float) -> None:
        codec = self._codec
        if message.is_error_frame or message.is_remote_frame or message.is_extended_id:
            self.stats.unknown_frames += 1
            return
        frame_id = message.arbitration_id
        if frame_id == codec.request_id:
            self.stats.requests += 1
            if not self._silent(now):
                self._report()
        elif frame_id == codec.setpoint_id:
            if len(message.data) != 8:
                self.stats.malformed_frames += 1
                return
            try:
                angles, counter = codec.decode_setpoint(bytes(message.data))
            except Exception:  # cantools raises several kinds on a bad payload
                self.stats.malformed_frames += 1
                return
            if self._last_counter is not None and counter != (self._last_counter + 1) % 16:
                self.stats.counter_gaps += 1
            self._last_counter = counter
            self._setpoint_counter = counter
            self.stats.setpoints += 1
            if self._first_setpoint is None:
                self._first_setpoint = now
            if not self.fault:
                self.target = float(angles[self.joint])
            if not self._silent(now):
                self._report()
        elif frame_id not in codec.status_ids:
            self.stats.unknown_frames += 1

    def _run(self) -> None:
        last = time.perf_counter()
        while not self._stop.is_set():
            message = self._bus.recv(timeout=0.001)
            now = time.perf_counter()
            self._advance(now - last, now)
            last = now
            if message is not None:
                self._handle(message, now)


def start_simulated_joints(
    start: Any = (0.0, 0.0, 0.0, 0.0),
    models: Any = None,
    *,
    interface: str = "virtual",
    channel: str = "cukekin",
    seed: int = 0,
) -> list[SimulatedJoint]:
    """Start four simulated joint controllers on a bus.

    Args:
        start: Power-up angles [rad], 4 values.
        models: One :class:`ServoModel` for all, or four; default models.
        interface: python-can interface.
        channel: Bus channel.
        seed: Seed of their noise (joint k uses ``seed + k``).

    Returns:
        The running nodes; call ``stop()`` on each when done.
    """
    if models is None or isinstance(models, ServoModel):
        models = [models] * 4
    return [
        SimulatedJoint(
            k, float(start[k]), models[k], interface=interface, channel=channel, seed=seed + k
        ).start()
        for k in range(4)
    ]
