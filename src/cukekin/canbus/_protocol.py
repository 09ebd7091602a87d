"""The set-point protocol, as data: a DBC file, and a codec that uses it.

Layout (see cukekin.dbc and docs/can.md): one 8-byte SETPOINT frame (0x100)
carries all four joint angles, signed 15-bit at 0.01 deg (+-163.83 deg), and a
4-bit rolling counter; each joint answers with a 5-byte STATUS frame (0x181 ..
0x184): its angle (signed 16-bit, 0.01 deg), the counter of the last set-point
it applied, ready and fault flags, its own rolling counter and a fault code;
REPORT_REQUEST (0x080) asks every joint to report now.

Scaling is done here (round to the nearest step, so encode and decode are exact
to the resolution both ways) from the scale and range the DBC gives; cantools
packs the bits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np

from .._errors import FrameEncodeError, InvalidArgumentError, MissingDependency, ShapeError
from .._typing import FloatArray
from .._validate import as_float_array
from ..cucumber import JOINT_NAMES

__all__ = ["DBC_PATH", "JOINTS", "Codec", "JointStatus", "bus_load", "frame_bits"]

JOINTS = JOINT_NAMES
"""The joints on the bus, in frame order: the arm's joint names."""
DBC_PATH = resources.files("cukekin.canbus") / "cukekin.dbc"


def _cantools() -> Any:
    try:
        import cantools
    except ImportError as exc:  # pragma: no cover - the can extra is a test dependency
        raise MissingDependency("cantools", "can") from exc
    return cantools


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


class Codec:
    """Encode and decode the protocol's frames with the DBC.

    Args:
        dbc: Path of a DBC file with the same message names; the packaged
            cukekin.dbc by default.
    """

    def __init__(self, dbc: Any = None) -> None:
        cantools = _cantools()
        try:
            if dbc is None:
                self.db = cantools.database.load_string(DBC_PATH.read_text(), database_format="dbc")
            else:
                self.db = cantools.database.load_file(str(dbc))
            self.setpoint = self.db.get_message_by_name("SETPOINT")
            self.request = self.db.get_message_by_name("REPORT_REQUEST")
            self.status = [self.db.get_message_by_name(f"{j.upper()}_STATUS") for j in JOINTS]
        except (OSError, KeyError, cantools.database.Error) as exc:
            raise InvalidArgumentError(
                "dbc", "a DBC with SETPOINT, REPORT_REQUEST and <JOINT>_STATUS messages", str(exc)
            ) from exc
        self.setpoint_id = int(self.setpoint.frame_id)
        self.request_id = int(self.request.frame_id)
        self.status_ids = tuple(int(m.frame_id) for m in self.status)
        signals = [self.setpoint.get_signal_by_name(f"theta{k + 1}") for k in range(4)]
        self.angle_scale = float(signals[0].scale)  # [deg] per count
        self.angle_min = float(signals[0].minimum)
        self.angle_max = float(signals[0].maximum)
        self.counter_modulo = 2 ** int(self.setpoint.get_signal_by_name("counter").length)
        status_angle = self.status[0].get_signal_by_name("angle")
        self.status_scale = float(status_angle.scale)
        self.status_min = float(status_angle.minimum)
        self.status_max = float(status_angle.maximum)

    # -- set-points -------------------------------------------------------------

    def setpoint_counts(self, q: Any) -> np.ndarray:
        """Integer counts of set-points, validated before anything is sent.

        Args:
            q: Joint angles [rad], shape ``(4,)`` or ``(N, 4)``.

        Returns:
            int64 counts, same shape.

        Raises:
            FrameEncodeError: a value is NaN, infinite or out of range (the
                first one, with its sample index).
        """
        angles = as_float_array(q, "q", last=4, finite=False)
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
            counter: Rolling counter (taken modulo 16).
        """
        counts = self.setpoint_counts(q)
        if counts.shape != (4,):
            raise ShapeError("q", "shape (4,), one set-point", f"shape {counts.shape}")
        return self._pack_setpoint(counts, counter)

    def _pack_setpoint(self, counts: np.ndarray, counter: int) -> bytes:
        data = {f"theta{k + 1}": int(counts[k]) for k in range(4)}
        data["counter"] = int(counter) % self.counter_modulo
        return bytes(self.setpoint.encode(data, scaling=False, strict=True))

    def encode_trajectory(self, q: Any, first_counter: int = 0) -> list[bytes]:
        """SETPOINT payloads of a whole sampled trajectory, all validated first.

        Args:
            q: Joint angles [rad], shape ``(N, 4)``.
            first_counter: Counter of the first frame.
        """
        counts = self.setpoint_counts(q)
        if counts.ndim != 2:
            raise ShapeError("q", "shape (N, 4)", f"shape {counts.shape}")
        return [self._pack_setpoint(c, first_counter + i) for i, c in enumerate(counts)]

    def decode_setpoint(self, data: bytes) -> tuple[FloatArray, int]:
        """Joint angles [rad] and counter of a SETPOINT payload."""
        raw = self.setpoint.decode(bytes(data), scaling=False, decode_choices=False)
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
        """The payload of joint ``joint``'s STATUS frame (``angle`` in rad)."""
        degrees = math.degrees(angle)
        count = round(degrees / self.status_scale) if math.isfinite(degrees) else None
        low = round(self.status_min / self.status_scale)
        high = round(self.status_max / self.status_scale)
        if count is None or not low <= count <= high:
            raise FrameEncodeError("angle", degrees, self.status_min, self.status_max)
        data = {
            "angle": count,
            "setpoint_counter": setpoint_counter % 16,
            "ready": int(ready),
            "fault": int(fault),
            "counter": counter % 16,
            "fault_code": fault_code,
        }
        return bytes(self.status[joint].encode(data, scaling=False, strict=True))

    def decode_status(self, frame_id: int, data: bytes) -> JointStatus:
        """Decode a STATUS frame; raises ``ValueError`` for a foreign or short frame."""
        joint = self.status_ids.index(frame_id)
        raw = self.status[joint].decode(bytes(data), scaling=False, decode_choices=False)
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
        """The payload of a REPORT_REQUEST frame."""
        return bytes(self.request.encode({"request": request % 256}, scaling=False))


def frame_bits(dlc: int, worst_case_stuffing: bool = True) -> int:
    """Bits on the wire of a CAN 2.0A data frame with ``dlc`` data bytes.

    44 bits of frame (SOF, 11-bit identifier, RTR, IDE, r0, DLC, CRC, its
    delimiter, ACK slot and delimiter, EOF), 3 of interframe space, the data;
    the 34 + 8 dlc bits from SOF to the CRC are stuffed, worst case one bit
    in four after the first.
    """
    stuffed = 34 + 8 * dlc
    stuffing = (stuffed - 1) // 4 if worst_case_stuffing else 0
    return 47 + 8 * dlc + stuffing


def bus_load(
    frames_per_period: dict[int, int], period: float = 0.01, bitrate: float = 1e6
) -> tuple[float, float]:
    """Fraction of the bus a periodic traffic pattern occupies.

    Args:
        frames_per_period: Frames per period, keyed by data length (DLC).
        period: The period [s].
        bitrate: Bus bit rate [bit/s] (the paper's 1 Mbit/s).

    Returns:
        ``(best, worst)`` load, without and with worst-case bit stuffing.
    """
    best = sum(n * frame_bits(d, False) for d, n in frames_per_period.items())
    worst = sum(n * frame_bits(d, True) for d, n in frames_per_period.items())
    return best / (bitrate * period), worst / (bitrate * period)
