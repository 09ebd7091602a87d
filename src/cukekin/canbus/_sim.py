"""Simulated joint servo controllers: bus nodes that behave like the paper's DSPs."""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError
from .._validate import as_float_array, describe
from ._bus import can_module, open_bus
from ._check import as_flag, as_int, as_name, as_wait
from ._protocol import JOINTS, SETPOINT_BYTES, Codec
from ._stats import NodeStats, Tally
from ._streamer import DRIVER_ERRORS

__all__ = ["ServoModel", "SimulatedJoint", "start_simulated_joints"]

DRIVE_FAULT = 1
ENCODER_FAULT = 2
POLL = 0.001
"""How long one receive waits [s]; the servo model advances at least this often."""


def _optional_wait(value: Any, name: str) -> float | None:
    return None if value is None else as_wait(value, name, positive=False)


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
        values = {
            "lag": as_wait(self.lag, "lag", positive=False),
            "precision": as_wait(self.precision, "precision", positive=False, high=360.0),
            "noise": as_wait(self.noise, "noise", positive=False, high=360.0),
            "fault_after": _optional_wait(self.fault_after, "fault_after"),
            "silent": as_flag(self.silent, "silent"),
            "silent_after": _optional_wait(self.silent_after, "silent_after"),
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)


class SimulatedJoint:
    """One joint controller on a bus, in its own thread.

    It answers REPORT_REQUEST with its angle, follows the SETPOINT frames'
    angle for its joint through the :class:`ServoModel`, and answers every
    set-point with a STATUS frame. Frames it does not know, or cannot decode,
    are ignored and counted in :attr:`stats`. An angle its STATUS frame cannot
    carry (beyond +-327.67 deg, e.g. with huge noise) is an encoder fault
    (code 2): it holds and reports the fault, it never goes silent.

    Args:
        joint: Joint index, 0 (waist) .. 3 (wrist).
        start_angle: Angle at power-up [rad], within the STATUS frame's
            +-327.67 deg.
        model: Servo behaviour.
        interface: python-can interface of its own bus connection.
        channel: Bus channel.
        seed: Seed of the measurement noise, >= 0.

    Raises:
        InvalidArgumentError: an argument of the wrong type or range (a start
            angle the STATUS frame cannot carry is refused here).
        BusError: the bus cannot be opened.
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
        self.joint = as_int(joint, "joint", low=0, high=len(JOINTS) - 1)
        codec = Codec()
        angle = as_float_array(start_angle, "start_angle")
        if angle.shape != () or not codec.status_encodable(float(angle)):
            raise InvalidArgumentError(
                "start_angle",
                f"one angle a STATUS frame can carry, [{codec.status_min}, {codec.status_max}] deg",
                describe(start_angle),
            )
        if model is not None and not isinstance(model, ServoModel):
            raise InvalidArgumentError("model", "a ServoModel or None", describe(model))
        seed = as_int(seed, "seed", low=0)
        self.name = JOINTS[self.joint]
        self.model = model or ServoModel()
        self.angle = float(angle)
        self.target = self.angle
        self.fault = False
        self.fault_code = 0
        self._tally = Tally(NodeStats)
        self._codec = codec
        self._rng = np.random.default_rng(seed)
        self._stop = threading.Event()
        self._first_setpoint: float | None = None
        self._last_counter: int | None = None
        self._setpoint_counter = 0
        self._counter = 0
        self._thread = threading.Thread(target=self._run, name=f"sim-{self.name}", daemon=True)
        self._bus = open_bus(as_name(interface, "interface"), as_name(channel, "channel"))

    @property
    def stats(self) -> NodeStats:
        """What it received (a snapshot)."""
        return self._tally.snapshot(NodeStats)

    def start(self) -> SimulatedJoint:
        """Start the node's thread."""
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop the thread and close its bus connection."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=1.0)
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

    def _set_fault(self, code: int) -> None:
        if not self.fault:
            self.fault, self.fault_code = True, code

    def _advance(self, dt: float, now: float) -> None:
        model = self.model
        started = self._first_setpoint
        if (
            model.fault_after is not None
            and started is not None
            and now - started >= model.fault_after
        ):
            self._set_fault(DRIVE_FAULT)
        if self.fault:
            return
        error = self.target - self.angle
        if abs(error) <= math.radians(model.precision):
            return
        gain = 1.0 if model.lag == 0.0 else 1.0 - math.exp(-dt / model.lag)
        self.angle += error * gain

    def _report(self) -> None:
        can = can_module()
        codec = self._codec
        noise = self._rng.normal(0.0, self.model.noise) if self.model.noise else 0.0
        reading = self.angle + math.radians(noise)
        if not codec.status_encodable(reading):
            self._set_fault(ENCODER_FAULT)  # the encoder reads beyond what the frame carries
            reading = codec.clamp_status_angle(reading)
        data = codec.encode_status(
            self.joint,
            reading,
            setpoint_counter=self._setpoint_counter,
            ready=not self.fault,
            fault=self.fault,
            counter=self._counter,
            fault_code=self.fault_code,
        )
        self._counter += 1
        message = can.Message(
            arbitration_id=codec.status_ids[self.joint], data=data, is_extended_id=False
        )
        try:
            self._bus.send(message)
        except (can.CanError, *DRIVER_ERRORS):
            pass  # a real node would retry; the monitor notices the silence

    def _handle(self, message: Any, now: float) -> None:
        codec = self._codec
        if message.is_error_frame or message.is_remote_frame or message.is_extended_id:
            self._tally.add("unknown_frames")
            return
        frame_id = message.arbitration_id
        if frame_id == codec.request_id:
            self._tally.add("requests")
            if not self._silent(now):
                self._report()
        elif frame_id == codec.setpoint_id:
            if len(message.data) != SETPOINT_BYTES:
                self._tally.add("malformed_frames")
                return
            try:
                angles, counter = codec.decode_setpoint(bytes(message.data))
            except InvalidArgumentError:
                self._tally.add("malformed_frames")
                return
            if not codec.follows(self._last_counter, counter):
                self._tally.add("counter_gaps")
            self._last_counter = counter
            self._setpoint_counter = counter
            self._tally.add("setpoints")
            if self._first_setpoint is None:
                self._first_setpoint = now
            if not self.fault:
                self.target = float(angles[self.joint])
            if not self._silent(now):
                self._report()
        elif frame_id not in codec.status_ids:
            self._tally.add("unknown_frames")

    def _run(self) -> None:
        can = can_module()
        last = time.perf_counter()
        while not self._stop.is_set():
            try:
                message = self._bus.recv(timeout=POLL)
            except (can.CanError, *DRIVER_ERRORS):
                message = None
                self._stop.wait(POLL)
            now = time.perf_counter()
            self._advance(now - last, now)
            last = now
            if message is not None:
                self._handle(message, now)


def start_simulated_joints(
    start: Any = (0.0, 0.0, 0.0, 0.0),
    models: ServoModel | Sequence[ServoModel] | None = None,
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
        seed: Seed of their noise (joint k uses ``seed + k``), >= 0.

    Returns:
        The running nodes; call ``stop()`` on each when done.

    Raises:
        InvalidArgumentError: an argument of the wrong type, shape or range;
            no node is left running.
    """
    angles = as_float_array(start, "start", last=4)
    if angles.shape != (4,):
        raise InvalidArgumentError("start", "4 angles, shape (4,)", f"shape {angles.shape}")
    if models is None or isinstance(models, ServoModel):
        chosen: list[Any] = [models] * 4
    elif isinstance(models, Sequence) and len(models) == 4:
        chosen = list(models)
    else:
        raise InvalidArgumentError("models", "None, a ServoModel or 4 of them", describe(models))
    if not all(m is None or isinstance(m, ServoModel) for m in chosen):
        raise InvalidArgumentError("models", "None, a ServoModel or 4 of them", describe(models))
    seed = as_int(seed, "seed", low=0)
    nodes: list[SimulatedJoint] = []
    try:
        for k in range(4):
            nodes.append(
                SimulatedJoint(
                    k,
                    float(angles[k]),
                    chosen[k],
                    interface=interface,
                    channel=channel,
                    seed=seed + k,
                )
            )
    except BaseException:
        for node in nodes:
            node.stop()
        raise
    return [node.start() for node in nodes]
