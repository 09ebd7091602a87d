"""Simulated joint servo controllers: bus nodes that behave like the paper's DSPs."""

from __future__ import annotations

import math
import threading
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError
from .._validate import as_float_array, as_int, describe
from ._bus import can_module, open_bus
from ._check import as_flag, as_name, as_real, as_wait
from ._protocol import JOINTS, SETPOINT_BYTES, Codec
from ._stats import NodeStats, Tally
from ._streamer import DRIVER_ERRORS

__all__ = ["DEAD_BAND", "ServoModel", "SimulatedJoint", "start_simulated_joints"]

DRIVE_FAULT = 1
ENCODER_FAULT = 2
POLL = 0.001
"""How long one receive waits [s]; the servo model advances at least this often."""


def _optional_wait(value: Any, name: str) -> float | None:
    return None if value is None else as_wait(value, name, positive=False)


DEAD_BAND = math.radians(0.5)
"""The default dead band [rad] of a simulated servo, inside the paper's 0 to 1 deg."""


def _angle(value: Any, name: str) -> float:
    """A finite angle [rad] in ``[0, 2 pi]``."""
    angle = as_real(value, name, nonnegative=True)
    if angle > 2.0 * math.pi:
        raise InvalidArgumentError(name, "an angle in [0, 2 pi] rad", f"{angle!r} rad")
    return angle


def _deprecated_degrees(old: str, new: str, value: Any) -> float:
    """The value [rad] of a keyword that took degrees, with a DeprecationWarning."""
    warnings.warn(
        f"ServoModel({old}=...) in degrees is deprecated: pass {new}= in radians "
        f"({new}=math.radians({old}))",
        DeprecationWarning,
        stacklevel=3,
    )
    degrees = as_real(value, old, nonnegative=True)
    if degrees > 360.0:
        raise InvalidArgumentError(old, "an angle in [0, 360] deg", f"{degrees!r} deg")
    return math.radians(degrees)


@dataclass(frozen=True, init=False)
class ServoModel:
    """How a simulated joint follows its set-points (SI units: s and rad).

    Attributes:
        lag: First-order time constant of the servo [s].
        dead_band: Errors below it are not corrected [rad], so the joint
            settles within this of its set-point (the paper's single-joint
            precision is 0 to 1 deg: 0 to 0.0175 rad).
        noise_std: Standard deviation of the reported angle [rad].
        fault_after: Seconds after the first set-point at which the drive
            faults (it then holds and reports fault code 1); None for never.
        silent: Never answer (a dead node).
        silent_after: Stop answering this many seconds after the first
            set-point (a node that dies mid-stream); None for never.

    ``precision=`` and ``noise=`` (the same in degrees, also as the second and
    third positional arguments) still work, with a ``DeprecationWarning``;
    they go in the next release.

    Example:
        >>> import math
        >>> from cukekin import canbus
        >>> canbus.ServoModel(dead_band=math.radians(0.5)).dead_band == math.radians(0.5)
        True
    """

    lag: float
    dead_band: float
    noise_std: float
    fault_after: float | None
    silent: bool
    silent_after: float | None

    def __init__(
        self,
        lag: float = 0.05,
        precision: float | None = None,
        noise: float | None = None,
        fault_after: float | None = None,
        silent: bool = False,
        silent_after: float | None = None,
        *,
        dead_band: float | None = None,
        noise_std: float | None = None,
    ) -> None:
        """Check and store the model; ``precision`` and ``noise`` [deg] are deprecated."""
        if precision is not None:
            if dead_band is not None:
                raise InvalidArgumentError("precision", "not given with dead_band", "both")
            dead_band = _deprecated_degrees("precision", "dead_band", precision)
        if noise is not None:
            if noise_std is not None:
                raise InvalidArgumentError("noise", "not given with noise_std", "both")
            noise_std = _deprecated_degrees("noise", "noise_std", noise)
        values = {
            "lag": as_wait(lag, "lag", positive=False),
            "dead_band": DEAD_BAND if dead_band is None else _angle(dead_band, "dead_band"),
            "noise_std": 0.0 if noise_std is None else _angle(noise_std, "noise_std"),
            "fault_after": _optional_wait(fault_after, "fault_after"),
            "silent": as_flag(silent, "silent"),
            "silent_after": _optional_wait(silent_after, "silent_after"),
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)

    @property
    def precision(self) -> float:
        """Deprecated: :attr:`dead_band` in degrees."""
        return self._degrees("precision", "dead_band")

    @property
    def noise(self) -> float:
        """Deprecated: :attr:`noise_std` in degrees."""
        return self._degrees("noise", "noise_std")

    def _degrees(self, old: str, new: str) -> float:
        warnings.warn(
            f"ServoModel.{old} [deg] is deprecated: use {new} [rad]",
            DeprecationWarning,
            stacklevel=3,
        )
        value: float = getattr(self, new)
        return math.degrees(value)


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
        self.joint = as_int(joint, "joint", minimum=0, maximum=len(JOINTS) - 1)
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
        seed = as_int(seed, "seed", minimum=0)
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
        self.channel = as_name(channel, "channel")
        self._bus = open_bus(as_name(interface, "interface"), self.channel)

    def __repr__(self) -> str:
        state = "running" if self._thread.is_alive() else "not running"
        fault = f", fault code {self.fault_code}" if self.fault else ""
        return (
            f"SimulatedJoint({self.joint} {self.name}, angle {self.angle:.6g} rad, "
            f"target {self.target:.6g} rad, {state}{fault}, channel {self.channel!r})"
        )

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
        if abs(error) <= model.dead_band:
            return
        gain = 1.0 if model.lag == 0.0 else 1.0 - math.exp(-dt / model.lag)
        self.angle += error * gain

    def _report(self) -> None:
        can = can_module()
        codec = self._codec
        noise = self._rng.normal(0.0, self.model.noise_std) if self.model.noise_std else 0.0
        reading = self.angle + noise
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
    seed = as_int(seed, "seed", minimum=0)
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
