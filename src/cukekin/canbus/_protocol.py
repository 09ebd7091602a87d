"""The set-point protocol, as data: a DBC file, and a codec that uses it.

Layout (see cukekin.dbc and docs/can.md): REPORT_REQUEST (0x020) asks every
joint to report now; one 8-byte SETPOINT frame (0x021) carries all four joint
angles, signed 15-bit at 0.01 deg (+-163.83 deg), and a 4-bit rolling counter;
each joint answers with a 5-byte STATUS frame (0x022 .. 0x025): its angle
(signed 16-bit, 0.01 deg), the counter of the last set-point it applied, ready
and fault flags, its own rolling counter and a fault code. The identifiers lie
outside CANopen's predefined connection set.

Scaling is done here (round to the nearest step, so encode and decode are exact
to the resolution both ways) from the scale and range the DBC gives; cantools
packs the bits. The counters' modulo is read from the DBC, once, here.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np

from .._errors import FrameEncodeError, InvalidArgumentError, MissingDependency, ShapeError
from .._typing import FloatArray
from .._validate import as_float_array, as_float_array_or_bool, as_int, describe
from ..cucumber import JOINT_NAMES
from ._check import as_flag, as_real

__all__ = ["DBC_PATH", "JOINTS", "Codec", "JointStatus"]

JOINTS = JOINT_NAMES
"""The joints on the bus, in frame order: the arm's joint names."""
DBC_PATH = resources.files("cukekin.canbus") / "cukekin.dbc"
SETPOINT_BYTES = 8
STATUS_BYTES = 5


def _cantools() -> Any:
    try:
        import cantools
    except ImportError as exc:  # pragma: no cover - the can extra is a test dependency
        raise MissingDependency("cantools", "can") from exc
    return cantools


def _payload(data: Any, length: int, name: str = "data") -> bytes:
    """``data`` as bytes of exactly ``length``, or an error naming ``name``."""
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise InvalidArgumentError(name, f"{length} bytes", describe(data))
    payload = bytes(data)
    if len(payload) != length:
        raise InvalidArgumentError(name, f"{length} bytes", f"{len(payload)} bytes")
    return payload


@dataclass(frozen=True)
class JointStatus:
    """A decoded STATUS frame.

    Attributes:
        joint: Joint index, 0 (waist) .. 3 (wrist).
        angle: Reported angle [rad].
        setpoint_counter: Counter of the last set-point frame applied.
        ready: Whether the controller follows set-points.
        fault: Whether it is in fault.
        counter: Its own rolling counter.
        fault_code: 0 none, 1 drive, 2 encoder, 3 set-point timeout.
    """

    joint: int
    angle: float
    setpoint_counter: int
    ready: bool
    fault: bool
    counter: int
    fault_code: int

    def __post_init__(self) -> None:
        values = {
            "joint": as_int(self.joint, "joint", minimum=0, maximum=len(JOINTS) - 1),
            "angle": as_real(self.angle, "angle"),
            "setpoint_counter": as_int(self.setpoint_counter, "setpoint_counter", minimum=0),
            "ready": as_flag(self.ready, "ready"),
            "fault": as_flag(self.fault, "fault"),
            "counter": as_int(self.counter, "counter", minimum=0),
            "fault_code": as_int(self.fault_code, "fault_code", minimum=0, maximum=255),
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)


class Codec:
    """Encode and decode the protocol's frames with the DBC.

    Args:
        dbc: Path of a DBC file with the same message names; the packaged
            cukekin.dbc by default.

    Attributes:
        counter_modulo: Modulo of every rolling counter (16: 4 bits in the DBC).
    """

    def __init__(self, dbc: str | os.PathLike[str] | None = None) -> None:
        cantools = _cantools()
        if dbc is not None and not isinstance(dbc, (str, os.PathLike)):
            raise InvalidArgumentError("dbc", "a path of a DBC file, or None", describe(dbc))
        try:
            if dbc is None:
                self.db = cantools.database.load_string(DBC_PATH.read_text(), database_format="dbc")
            else:
                self.db = cantools.database.load_file(os.fspath(dbc), database_format="dbc")
            self.setpoint = self.db.get_message_by_name("SETPOINT")
            self.request = self.db.get_message_by_name("REPORT_REQUEST")
            self.status = [self.db.get_message_by_name(f"{j.upper()}_STATUS") for j in JOINTS]
            signals = [self.setpoint.get_signal_by_name(f"theta{k + 1}") for k in range(4)]
            status_angle = self.status[0].get_signal_by_name("angle")
            counters = [self.setpoint.get_signal_by_name("counter")]
            counters += [
                m.get_signal_by_name(n)
                for m in self.status
                for n in ("counter", "setpoint_counter")
            ]
        except Exception as exc:  # cantools and its parser raise many kinds; all mean a bad DBC
            raise InvalidArgumentError(
                "dbc", "a DBC with SETPOINT, REPORT_REQUEST and <JOINT>_STATUS messages", str(exc)
            ) from exc
        if len({c.length for c in counters}) != 1:
            raise InvalidArgumentError("dbc", "rolling counters of one length", str(dbc))
        self.setpoint_id = int(self.setpoint.frame_id)
        self.request_id = int(self.request.frame_id)
        self.status_ids = tuple(int(m.frame_id) for m in self.status)
        self.angle_scale = float(signals[0].scale)  # [deg] per count
        self.angle_min = float(signals[0].minimum)
        self.angle_max = float(signals[0].maximum)
        self.counter_modulo = 2 ** int(counters[0].length)
        self.status_scale = float(status_angle.scale)
        self.status_min = float(status_angle.minimum)
        self.status_max = float(status_angle.maximum)

    def follows(self, last: int | None, counter: int) -> bool:
        """Whether a rolling ``counter`` follows ``last`` (True for the first frame).

        Args:
            last: The previous frame's counter, or None for none yet.
            counter: This frame's counter.
        """
        counter = as_int(counter, "counter")
        if last is None:
            return True
        modulo: int = self.counter_modulo
        return counter % modulo == (as_int(last, "last") + 1) % modulo

    # -- set-points -------------------------------------------------------------

    def setpoint_counts(self, q: Any) -> np.ndarray:
        """Integer counts of set-points, validated before anything is sent.

        Args:
            q: Joint angles [rad], shape ``(4,)`` or ``(N, 4)``.

        Returns:
            int64 counts, same shape.

        Raises:
            ShapeError: ``q`` is not ``(4,)`` or ``(N, 4)``.
            FrameEncodeError: a value is NaN, infinite or out of range (the
                first one, with its sample index).
        """
        angles = as_float_array(q, "q", last=4, finite=False)
        if angles.ndim > 2:
            raise ShapeError("q", "shape (4,) or (N, 4)", f"shape {angles.shape}")
        with np.errstate(over="ignore", invalid="ignore"):
            degrees = np.degrees(angles)
            counts = np.rint(degrees / self.angle_scale)
        low = round(self.angle_min / self.angle_scale)
        high = round(self.angle_max / self.angle_scale)
        bad = ~((counts >= low) & (counts <= high))  # NaN fails too
        if bad.any():
            index = np.argwhere(bad)[0]
            sample = int(index[0]) if angles.ndim == 2 else None
            joint = int(index[-1])
            raise FrameEncodeError(
                f"theta{joint + 1}",
                float(degrees[tuple(index)]),
                self.angle_min,
                self.angle_max,
                sample,
            )
        return counts.astype(np.int64)

    def encode_setpoint(self, q: Any, counter: int) -> bytes:
        """The 8 data bytes of a SETPOINT frame.

        Args:
            q: Joint angles [rad], shape ``(4,)``.
            counter: Rolling counter (taken modulo :attr:`counter_modulo`).
        """
        counter = as_int(counter, "counter")
        counts = self.setpoint_counts(q)
        if counts.shape != (4,):
            raise ShapeError("q", "shape (4,), one set-point", f"shape {counts.shape}")
        return self.pack_setpoint(counts, counter)

    def pack_setpoint(self, counts: Any, counter: int) -> bytes:
        """The payload of wire counts (from :meth:`setpoint_counts`).

        Args:
            counts: Integer counts of the four angles, shape ``(4,)``.
            counter: Rolling counter (taken modulo :attr:`counter_modulo`).

        Raises:
            InvalidArgumentError: ``counts`` are not 4 integers in the signal's range.
        """
        values = (
            None if isinstance(counts, (str, bytes)) else as_float_array_or_bool(counts, "counts")
        )
        low = round(self.angle_min / self.angle_scale)
        high = round(self.angle_max / self.angle_scale)
        if (
            values is None
            or values.shape != (4,)
            or values.dtype.kind not in "iu"
            or not ((values >= low) & (values <= high)).all()
        ):
            raise InvalidArgumentError("counts", f"4 integers in [{low}, {high}]", describe(counts))
        data = {f"theta{k + 1}": int(values[k]) for k in range(4)}
        data["counter"] = as_int(counter, "counter") % self.counter_modulo
        return bytes(self.setpoint.encode(data, scaling=False, strict=True))

    def encode_trajectory(self, q: Any, first_counter: int = 0) -> list[bytes]:
        """SETPOINT payloads of a whole sampled trajectory, all validated first.

        Args:
            q: Joint angles [rad], shape ``(N, 4)``.
            first_counter: Counter of the first frame.
        """
        first_counter = as_int(first_counter, "first_counter")
        counts = self.setpoint_counts(q)
        if counts.ndim != 2:
            raise ShapeError("q", "shape (N, 4)", f"shape {counts.shape}")
        return [self.pack_setpoint(c, first_counter + i) for i, c in enumerate(counts)]

    def decode_setpoint(self, data: Any) -> tuple[FloatArray, int]:
        """Joint angles [rad] and counter of a SETPOINT payload.

        Args:
            data: The 8 data bytes.
        """
        raw = self._decode(self.setpoint, _payload(data, SETPOINT_BYTES))
        counts = np.array([raw[f"theta{k + 1}"] for k in range(4)], dtype=np.float64)
        return np.radians(counts * self.angle_scale), int(raw["counter"])

    # -- status -----------------------------------------------------------------

    def encode_status(
        self,
        joint: int,
        angle: float,
        *,
        setpoint_counter: int = 0,
        ready: bool = True,
        fault: bool = False,
        counter: int = 0,
        fault_code: int = 0,
    ) -> bytes:
        """The payload of joint ``joint``'s STATUS frame.

        Args:
            joint: Joint index, 0 (waist) .. 3 (wrist).
            angle: Its angle [rad].
            setpoint_counter: Counter of the last set-point applied (modulo
                :attr:`counter_modulo`).
            ready: Whether it follows set-points.
            fault: Whether it is in fault.
            counter: Its own rolling counter (modulo :attr:`counter_modulo`).
            fault_code: 0 .. 255 (0 none, 1 drive, 2 encoder, 3 set-point timeout).

        Raises:
            InvalidArgumentError: an argument of the wrong type or range.
            FrameEncodeError: ``angle`` is not finite or out of the signal's range.
        """
        joint = as_int(joint, "joint", minimum=0, maximum=len(JOINTS) - 1)
        angle = as_real(angle, "angle")
        data = {
            "angle": self._status_count(angle),
            "setpoint_counter": as_int(setpoint_counter, "setpoint_counter") % self.counter_modulo,
            "ready": int(as_flag(ready, "ready")),
            "fault": int(as_flag(fault, "fault")),
            "counter": as_int(counter, "counter") % self.counter_modulo,
            "fault_code": as_int(fault_code, "fault_code", minimum=0, maximum=255),
        }
        return bytes(self.status[joint].encode(data, scaling=False, strict=True))

    def status_encodable(self, angle: float) -> bool:
        """Whether a STATUS frame can carry ``angle``.

        Args:
            angle: An angle [rad].
        """
        try:
            self._status_count(as_real(angle, "angle"))
        except FrameEncodeError:
            return False
        return True

    def clamp_status_angle(self, angle: float) -> float:
        """``angle`` clamped into the STATUS signal's range (NaN gives 0).

        Args:
            angle: An angle [rad].
        """
        angle = as_real(angle, "angle")
        if math.isnan(angle):
            return 0.0
        low, high = math.radians(self.status_min), math.radians(self.status_max)
        return min(max(angle, low), high)

    def _status_count(self, angle: float) -> int:
        degrees = math.degrees(angle)
        count = round(degrees / self.status_scale) if math.isfinite(degrees) else None
        low = round(self.status_min / self.status_scale)
        high = round(self.status_max / self.status_scale)
        if count is None or not low <= count <= high:
            raise FrameEncodeError("angle", degrees, self.status_min, self.status_max)
        return count

    def decode_status(self, frame_id: int, data: Any) -> JointStatus:
        """Decode a STATUS frame.

        Args:
            frame_id: Its identifier, one of :attr:`status_ids`.
            data: The 5 data bytes.

        Raises:
            InvalidArgumentError: a foreign identifier, or not 5 bytes.
        """
        frame_id = as_int(frame_id, "frame_id")
        if frame_id not in self.status_ids:
            ids = ", ".join(f"0x{i:03X}" for i in self.status_ids)
            raise InvalidArgumentError("frame_id", f"a STATUS identifier ({ids})", hex(frame_id))
        joint = self.status_ids.index(frame_id)
        raw = self._decode(self.status[joint], _payload(data, STATUS_BYTES))
        return JointStatus(
            joint,
            math.radians(raw["angle"] * self.status_scale),
            int(raw["setpoint_counter"]),
            bool(raw["ready"]),
            bool(raw["fault"]),
            int(raw["counter"]),
            int(raw["fault_code"]),
        )

    def encode_request(self, request: int = 0) -> bytes:
        """The payload of a REPORT_REQUEST frame.

        Args:
            request: Sequence number (taken modulo 256).
        """
        request = as_int(request, "request") % 256
        return bytes(self.request.encode({"request": request}, scaling=False))

    @staticmethod
    def _decode(message: Any, payload: bytes) -> dict[str, Any]:
        try:
            raw: dict[str, Any] = message.decode(payload, scaling=False, decode_choices=False)
        except Exception as exc:  # cantools' DecodeError and friends
            raise InvalidArgumentError("data", f"a {message.name} payload", repr(payload)) from exc
        return raw
