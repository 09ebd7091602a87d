"""Fakes of the CAN tests: a clock that only sleep() advances, a bus that stalls."""

from __future__ import annotations

from typing import Any

import can

__all__ = ["FakeClock", "StallingBus"]


class FakeClock:
    """Time that only sleep() (and a microsecond per read) advances."""

    def __init__(self) -> None:
        self.now = 0.0

    def clock(self) -> float:
        self.now += 1e-6
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds


class StallingBus(can.BusABC):
    """A bus whose send blocks ``stall`` seconds (of the fake clock) on frame ``at``."""

    def __init__(self, channel: str, clock: FakeClock, at: int, stall: float) -> None:
        super().__init__(channel=channel)
        self.inner = can.Bus(interface="virtual", channel=channel)
        self.fake, self.at, self.stall = clock, at, stall
        self.sent_at: list[float] = []

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        if len(self.sent_at) == self.at:
            self.fake.sleep(self.stall)
        self.inner.send(msg, timeout)
        self.sent_at.append(self.fake.now)

    def _recv_internal(self, timeout: float | None) -> tuple[Any, bool]:
        return self.inner.recv(timeout), False

    def shutdown(self) -> None:
        self.inner.shutdown()
        super().shutdown()
