"""Counts of what a bus node received: one base, the monitor's and a joint's additions."""

from __future__ import annotations

import threading
from dataclasses import asdict, dataclass, fields
from typing import Any, TypeVar

from .._validate import as_int

__all__ = ["BusStats", "FrameStats", "NodeStats", "Tally"]


@dataclass(frozen=True)
class FrameStats:
    """What a node received that it could not use.

    Attributes:
        unknown_frames: Frames with an identifier it does not handle (or an
            extended, remote or error frame).
        malformed_frames: Frames of its protocol it could not decode.
        counter_gaps: Frames whose rolling counter did not follow the last one
            (a lost, reordered or repeated frame).
    """

    unknown_frames: int = 0
    malformed_frames: int = 0
    counter_gaps: int = 0

    def __post_init__(self) -> None:
        for item in fields(self):
            value = as_int(getattr(self, item.name), item.name, minimum=0)
            object.__setattr__(self, item.name, value)


@dataclass(frozen=True)
class BusStats(FrameStats):
    """What the upper monitor received (a snapshot).

    Attributes:
        statuses: STATUS frames used.
        duplicate_frames: STATUS frames that showed a second node answering
            as the same joint.
    """

    statuses: int = 0
    duplicate_frames: int = 0


@dataclass(frozen=True)
class NodeStats(FrameStats):
    """What a simulated joint received (a snapshot).

    Attributes:
        setpoints: SETPOINT frames applied.
        requests: REPORT_REQUEST frames answered or ignored.
    """

    setpoints: int = 0
    requests: int = 0


S = TypeVar("S", bound=FrameStats)


class Tally:
    """Thread-safe counters that hand out frozen snapshots of a stats class."""

    def __init__(self, kind: type[FrameStats]) -> None:
        self._kind = kind
        self._counts: dict[str, int] = dict.fromkeys(asdict(kind()), 0)
        self._lock = threading.Lock()

    def add(self, name: str, count: int = 1) -> None:
        """Add ``count`` to the counter ``name``."""
        with self._lock:
            self._counts[name] += count

    def get(self, name: str) -> int:
        """The counter ``name`` now."""
        with self._lock:
            return self._counts[name]

    def snapshot(self, kind: type[S]) -> S:
        """The counts now, as a frozen ``kind``."""
        with self._lock:
            counts: dict[str, Any] = dict(self._counts)
        return kind(**counts)
