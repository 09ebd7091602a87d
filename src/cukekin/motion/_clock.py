"""The controller clock: the paper's 10 ms set-point period and sample times on it."""

from __future__ import annotations

import math

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, describe

__all__ = ["CAN_PERIOD", "MAX_CLOCK_SAMPLES", "clock_overrun", "controller_clock", "whole_ticks"]

CAN_PERIOD = 0.01
"""[s] The paper's set-point period: 10 ms."""

MAX_CLOCK_SAMPLES = 10_000_000
"""Most samples :func:`controller_clock` makes (27 hours at 10 ms): a larger
request is a unit mistake, refused before it exhausts the memory."""


def clock_overrun(got: str) -> InvalidArgumentError:
    """The error of a motion longer than the clock allows (``got``: what it would take)."""
    return InvalidArgumentError(
        "vmax", f"limits that allow the motion within {MAX_CLOCK_SAMPLES} periods", got
    )


def whole_ticks(duration: ArrayLike, period: float) -> FloatArray:
    """Clock periods a duration takes, rounded up: the one tick-rounding rule.

    A duration a hair above a whole number of periods (float noise, 1e-9 of the
    count) is that number, so a move planned for 2.0 s on a 10 ms clock has 200
    periods, not 201.

    Args:
        duration: Durations [s] >= 0, a scalar or an array.
        period: Clock period [s] > 0.

    Returns:
        Whole numbers of periods (float64), the shape of ``duration``.
    """
    ticks = np.asarray(duration, dtype=np.float64) / period
    whole: FloatArray = np.ceil(ticks - 1e-9 * np.maximum(1.0, ticks))
    return whole


def controller_clock(
    duration: float, period: float = CAN_PERIOD, *, round_up: bool = True, t0: float = 0.0
) -> tuple[FloatArray, float]:
    """Sample times of a move on a fixed-period clock, both ends included.

    Args:
        duration: Move duration [s] >= 0.
        period: Clock period [s] > 0 (default 10 ms, the CAN period).
        round_up: Stretch the duration to a whole number of periods, so every
            sample, the last included, falls on the clock; else the last
            sample is the exact end, closer than a period to the one before.
        t0: Time of the first sample [s], finite.

    Returns:
        ``(t, duration)``: sample times ``t0 + k * period`` (and the end), and
        the duration the samples cover.

    Raises:
        InvalidArgumentError: a duration < 0, a period <= 0, more than
            ``MAX_CLOCK_SAMPLES`` samples, a non-numeric argument.
        NonFiniteError: a NaN or infinite argument.
    """
    duration = as_float(duration, "duration")
    period = as_float(period, "period")
    t0 = as_float(t0, "t0")
    if not isinstance(round_up, (bool, np.bool_)):
        raise InvalidArgumentError("round_up", "True or False", describe(round_up))
    if not duration >= 0.0:
        raise InvalidArgumentError("duration", "a duration >= 0 [s]", repr(duration))
    if not period > 0.0:
        raise InvalidArgumentError("period", "a period > 0 [s]", repr(period))
    # A duration a hair above a whole number of periods is that number.
    ticks = duration / period
    if not ticks < MAX_CLOCK_SAMPLES:
        raise InvalidArgumentError(
            "duration",
            f"at most {MAX_CLOCK_SAMPLES} periods of {period!r} s (check the units)",
            f"{duration!r} s",
        )
    whole = int(whole_ticks(duration, period))
    times = t0 + np.arange(whole + 1, dtype=np.float64) * period
    if not (math.isfinite(float(times[-1])) and math.isfinite(t0 + duration)):
        raise InvalidArgumentError("t0", "a start time with a finite end [s]", repr(t0))
    if round_up:
        return times, whole * period
    times[-1] = t0 + duration
    return times, duration
