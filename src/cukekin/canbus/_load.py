"""Bits on the wire and bus load of the protocol's frames (CAN 2.0A)."""

from __future__ import annotations

from collections.abc import Mapping

from .._errors import InvalidArgumentError
from .._validate import as_int, describe
from ..motion import CAN_PERIOD
from ._check import as_flag, as_real

__all__ = ["bus_load", "frame_bits"]

MAX_DLC = 8
MAX_FRAMES = 10**9


def frame_bits(dlc: int, worst_case_stuffing: bool = True) -> int:
    """Bits on the wire of a CAN 2.0A data frame with ``dlc`` data bytes.

    44 bits of frame (SOF, 11-bit identifier, RTR, IDE, r0, DLC, CRC, its
    delimiter, ACK slot and delimiter, EOF), 3 of interframe space, the data;
    the 34 + 8 dlc bits from SOF to the CRC are stuffed, worst case one bit
    in four after the first.

    Args:
        dlc: Data bytes, 0 .. 8.
        worst_case_stuffing: Whether to add the worst-case stuff bits.
    """
    dlc = as_int(dlc, "dlc", minimum=0, maximum=MAX_DLC)
    stuffed = 34 + 8 * dlc
    stuffing = (stuffed - 1) // 4 if as_flag(worst_case_stuffing, "worst_case_stuffing") else 0
    return 47 + 8 * dlc + stuffing


def bus_load(
    frames_per_period: Mapping[int, int], period: float = CAN_PERIOD, bitrate: float = 1e6
) -> tuple[float, float]:
    """Fraction of the bus a periodic traffic pattern occupies.

    Args:
        frames_per_period: Frames per period, keyed by data length (DLC).
        period: The period [s].
        bitrate: Bus bit rate [bit/s] (the paper's 1 Mbit/s).

    Returns:
        ``(best, worst)`` load, without and with worst-case bit stuffing.
    """
    if not isinstance(frames_per_period, Mapping):
        raise InvalidArgumentError(
            "frames_per_period", "a mapping {dlc: frames}", describe(frames_per_period)
        )
    pairs = [
        (
            as_int(dlc, "frames_per_period (a key, the DLC)", minimum=0, maximum=MAX_DLC),
            as_int(n, "frames_per_period (a value, frames)", minimum=0, maximum=MAX_FRAMES),
        )
        for dlc, n in frames_per_period.items()
    ]
    period = as_real(period, "period", positive=True)
    bitrate = as_real(bitrate, "bitrate", positive=True)
    bits_per_period = bitrate * period
    if not bits_per_period >= 1.0:
        raise InvalidArgumentError(
            "period", "at least one bit time (bitrate * period >= 1)", repr(period)
        )
    best = sum(n * frame_bits(dlc, False) for dlc, n in pairs)
    worst = sum(n * frame_bits(dlc, True) for dlc, n in pairs)
    return best / bits_per_period, worst / bits_per_period
