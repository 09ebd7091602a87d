"""The monitor's receive thread: the latest status of each joint, bad frames counted."""

from __future__ import annotations

import math
import threading
import time
from typing import Any

from .._errors import InvalidArgumentError, JointsSilent
from ._bus import can_module
from ._errors import DuplicateNode
from ._protocol import JOINTS, STATUS_BYTES, Codec, JointStatus
from ._stats import BusStats, Tally
from ._streamer import DRIVER_ERRORS

__all__ = ["Collector"]

POLL = 0.005
"""How long one receive waits [s]; also the pause after a failing receive."""


class Collector:
    """Reads a bus in a thread; keeps each joint's latest status and when it came.

    A joint's rolling counter that repeats, or that jumps while the set-point
    counter it echoes stays the same, is a second node answering as that joint
    (one node never repeats its counter, and lost frames only make it jump
    forward between set-points): the joint is put in :attr:`duplicates`.

    Args:
        bus: The monitor's ``can.BusABC``.
        codec: The protocol codec.
    """

    def __init__(self, bus: Any, codec: Codec) -> None:
        self.bus = bus
        self.codec = codec
        self.latest: list[JointStatus | None] = [None] * len(JOINTS)
        self.received_at = [-math.inf] * len(JOINTS)
        self.duplicates: set[int] = set()
        self._tally = Tally(BusStats)
        self._cond = threading.Condition()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="monitor-rx", daemon=True)
        self._thread.start()

    @property
    def stats(self) -> BusStats:
        """A snapshot of the counts."""
        return self._tally.snapshot(BusStats)

    def _run(self) -> None:
        can = can_module()
        while not self._stop.is_set():
            try:
                message = self.bus.recv(timeout=POLL)
            except (can.CanError, *DRIVER_ERRORS):
                self._stop.wait(POLL)  # a failing bus must not spin this thread
                continue
            if message is not None:
                self._handle(message, time.perf_counter())

    def _handle(self, message: Any, now: float) -> None:
        codec = self.codec
        frame_id = message.arbitration_id
        foreign = message.is_extended_id or message.is_error_frame or message.is_remote_frame
        if foreign or frame_id not in codec.status_ids:
            if foreign or frame_id not in (codec.setpoint_id, codec.request_id):
                self._tally.add("unknown_frames")
            return
        try:
            if len(message.data) != STATUS_BYTES:
                raise InvalidArgumentError("data", f"{STATUS_BYTES} bytes", str(len(message.data)))
            status = codec.decode_status(frame_id, bytes(message.data))
        except InvalidArgumentError:
            self._tally.add("malformed_frames")
            return
        j = status.joint
        with self._cond:
            last = self.latest[j]
            if last is not None and not codec.follows(last.counter, status.counter):
                if status.counter == last.counter or (
                    status.setpoint_counter == last.setpoint_counter
                ):
                    self._tally.add("duplicate_frames")
                    self.duplicates.add(j)
                else:
                    self._tally.add("counter_gaps")
            self._tally.add("statuses")
            self.latest[j] = status
            self.received_at[j] = now
            self._cond.notify_all()

    def check_duplicates(self) -> None:
        """Raise :class:`DuplicateNode` if a second node answers as some joint."""
        if self.duplicates:
            raise DuplicateNode([JOINTS[k] for k in sorted(self.duplicates)])

    def wait_all_after(self, since: float, timeout: float) -> list[JointStatus]:
        """Statuses of all four joints received after ``since``, in joint order.

        Raises:
            JointsSilent: naming the joints that did not answer within ``timeout``.
            DuplicateNode: two nodes answer as the same joint.
        """
        deadline = time.perf_counter() + timeout
        with self._cond:
            while True:
                self.check_duplicates()
                missing = [k for k in range(len(JOINTS)) if self.received_at[k] <= since]
                if not missing:
                    return [s for s in self.latest if s is not None]
                left = deadline - time.perf_counter()
                if left <= 0:
                    raise JointsSilent([JOINTS[k] for k in missing], timeout)
                self._cond.wait(left)

    def close(self) -> None:
        """Stop the thread (it ends within one receive poll)."""
        self._stop.set()
        self._thread.join(timeout=1.0)
