"""What a stream did: frames sent and skipped, their times, and why it stopped."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import FloatArray
from .._validate import (
    as_float_array,
    as_float_array_or_bool,
    as_int,
    describe,
    frozen,
    frozen_copy,
)
from ._check import as_flag, as_wait
from ._stop import StopReason

__all__ = ["MAX_PERIOD", "MIN_PERIOD", "StreamReport", "period_of"]

MAX_PERIOD = 1.0
"""Longest set-point period accepted [s]."""
MIN_PERIOD = 1e-4
"""Shortest set-point period accepted [s] (a SETPOINT frame takes up to 135 us at 1 Mbit/s)."""


def period_of(value: Any) -> float:
    """A set-point period [s] in ``[MIN_PERIOD, MAX_PERIOD]``, or an error naming ``period``."""
    period = as_wait(value, "period", high=MAX_PERIOD)
    if period < MIN_PERIOD:
        raise InvalidArgumentError("period", f"at least {MIN_PERIOD:g} s", f"{period!r} s")
    return period


@dataclass(frozen=True, eq=False)
class StreamReport:
    """How a stream went.

    Attributes:
        frames_planned: Set-points to send.
        frames_sent: Set-points sent (each a complete frame of four joints).
        completed: Whether the stream ran to its last set-point (which is
            never skipped); :attr:`frames_skipped` says whether all went out.
        period: The nominal period [s].
        send_times: When each frame went out, from the first deadline [s],
            ``(frames_sent,)``.
        stop_reason: Why the stream ended early (None if it completed).
        frames_skipped: Set-points not sent (0 for a :class:`SetpointStreamer`,
            which never skips one: after a stall it sends the next unsent
            set-point, see :attr:`delay`).
        sent_index: The plan row of each frame sent, ``(frames_sent,)``;
            ``0 .. frames_sent - 1`` if None.
        delay: How far stalls of the bus or the host pushed the rest of the
            plan back [s] (the motion is delayed, every step stays within
            the limits); :attr:`deviation` measures against the plan's clock.
    """

    frames_planned: int
    frames_sent: int
    completed: bool
    period: float
    send_times: FloatArray = field(repr=False)
    stop_reason: StopReason | None = None
    frames_skipped: int = 0
    sent_index: Any = field(default=None, repr=False)
    delay: float = 0.0

    def __post_init__(self) -> None:
        planned = as_int(self.frames_planned, "frames_planned", minimum=0)
        sent = as_int(self.frames_sent, "frames_sent", minimum=0)
        if sent > planned:
            raise InvalidArgumentError(
                "frames_sent", f"at most frames_planned ({planned})", repr(sent)
            )
        skipped = as_int(self.frames_skipped, "frames_skipped", minimum=0)
        if sent + skipped > planned:
            raise InvalidArgumentError(
                "frames_skipped",
                f"at most frames_planned - frames_sent ({planned - sent})",
                repr(skipped),
            )
        completed = as_flag(self.completed, "completed")
        period = period_of(self.period)
        times = as_float_array(self.send_times, "send_times")
        if times.shape != (sent,):
            raise InvalidArgumentError(
                "send_times",
                f"shape ({sent},), one per frame of frames_sent",
                f"shape {times.shape}",
            )
        given = self.sent_index
        index = np.arange(sent) if given is None else as_float_array_or_bool(given, "sent_index")
        if (
            index.shape != (sent,)
            or index.dtype.kind not in "iu"
            or (sent and (index[0] < 0 or index[-1] >= planned or (np.diff(index) <= 0).any()))
        ):
            raise InvalidArgumentError(
                "sent_index",
                f"frames_sent ({sent}) increasing plan rows below frames_planned ({planned})",
                describe(index),
            )
        delay = as_float_array(self.delay, "delay")
        if delay.shape != () or not float(delay) >= 0:
            raise InvalidArgumentError("delay", "a number of seconds >= 0", describe(self.delay))
        reason = self.stop_reason
        if reason is not None and not isinstance(reason, StopReason):
            raise InvalidArgumentError("stop_reason", "a StopReason or None", describe(reason))
        if completed and (reason is not None or sent + skipped != planned):
            raise InvalidArgumentError(
                "completed",
                "True only without a stop_reason and with every set-point sent or skipped "
                "(frames_sent + frames_skipped == frames_planned)",
                "True",
            )
        for name, value in (
            ("frames_planned", planned),
            ("frames_sent", sent),
            ("frames_skipped", skipped),
            ("completed", completed),
            ("period", period),
            ("send_times", frozen_copy(times)),
            ("sent_index", frozen(index.astype(np.int64))),
            ("delay", float(delay)),
        ):
            object.__setattr__(self, name, value)

    @property
    def intervals(self) -> FloatArray:
        """Achieved intervals between the frames sent [s] (a skipped set-point's slot included)."""
        return np.diff(self.send_times)

    @property
    def mean_period(self) -> float:
        """Mean interval between the frames sent [s] (NaN for fewer than two frames).

        Above :attr:`period` when set-points were skipped; :attr:`deviation`
        measures the lateness against the deadlines.
        """
        return float(self.intervals.mean()) if self.frames_sent > 1 else math.nan

    @property
    def jitter(self) -> float:
        """Standard deviation of the intervals [s] (NaN for fewer than two frames)."""
        return float(self.intervals.std()) if self.frames_sent > 1 else math.nan

    @property
    def deviation(self) -> FloatArray:
        """Each frame's lateness against its absolute deadline [s] (never < 0)."""
        result: FloatArray = self.send_times - self.period * self.sent_index
        return result

    @property
    def p99_deviation(self) -> float:
        """99th percentile of the deviation from the deadlines [s]."""
        return float(np.percentile(self.deviation, 99)) if self.frames_sent else math.nan

    @property
    def max_deviation(self) -> float:
        """Largest deviation from the deadlines [s]."""
        return float(self.deviation.max()) if self.frames_sent else math.nan
