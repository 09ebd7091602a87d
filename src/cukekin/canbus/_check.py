"""Argument checks of the CAN side that the shared validators do not cover.

Integers (counters, indices, seeds), callbacks, names, buses and bounded
waits: each helper returns the value in a plain Python type or raises an
:class:`InvalidArgumentError` subclass naming the argument.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._errors import InvalidArgumentError
from .._validate import as_float, describe
from .._validate import as_int as _as_int

__all__ = [
    "MAX_WAIT",
    "as_bus",
    "as_callable",
    "as_flag",
    "as_int",
    "as_name",
    "as_real",
    "as_wait",
]

MAX_WAIT = 3600.0
"""Longest wait the CAN side accepts [s]: every timeout is bounded by it."""


def as_int(value: Any, name: str, *, low: int | None = None, high: int | None = None) -> int:
    """A Python int from an int or numpy integer (never a bool or a float), within bounds.

    The library's one integer check (:func:`cukekin._validate.as_int`), with the
    CAN side's keyword names.

    Args:
        value: The value.
        name: Argument name, for the message.
        low: Smallest accepted value, or None.
        high: Largest accepted value, or None.

    Returns:
        The value as a Python ``int``.

    Raises:
        InvalidArgumentError: not an integer, or out of ``[low, high]``.
    """
    return _as_int(value, name, minimum=low, maximum=high)


def as_wait(value: Any, name: str, *, positive: bool = True, high: float = MAX_WAIT) -> float:
    """A finite wait [s] in ``(0, high]`` (or ``[0, high]`` if not ``positive``).

    Args:
        value: The value [s].
        name: Argument name, for the message.
        positive: Whether 0 is refused.
        high: Largest accepted wait [s].

    Returns:
        The wait as a Python float.

    Raises:
        InvalidArgumentError: not a real number, or out of range.
        NonFiniteError: NaN or infinite.
    """
    seconds = as_real(value, name, positive=positive, nonnegative=not positive)
    if seconds > high:
        raise InvalidArgumentError(name, f"a wait of at most {high:g} s", f"{seconds!r} s")
    return seconds


def as_callable(value: Any, name: str, *, optional: bool = False) -> Any:
    """``value`` if it is callable (or None when ``optional``)."""
    if value is None and optional:
        return None
    if not callable(value):
        words = "a callable or None" if optional else "a callable"
        raise InvalidArgumentError(name, words, describe(value))
    return value


def as_name(value: Any, name: str) -> str:
    """A non-empty str (an interface, a channel, a unit)."""
    if not isinstance(value, str) or not value:
        raise InvalidArgumentError(name, "a non-empty string", describe(value))
    return value


def as_bus(value: Any, name: str = "bus") -> Any:
    """``value`` if it is a python-can bus (a ``can.BusABC``)."""
    from ._bus import can_module

    if not isinstance(value, can_module().BusABC):
        raise InvalidArgumentError(name, "a can.BusABC (see canbus.open_bus)", describe(value))
    return value


def as_real(
    value: Any,
    name: str,
    *,
    finite: bool = False,
    positive: bool = False,
    nonnegative: bool = False,
) -> float:
    """A real scalar as a float: :func:`as_float`, also for ints beyond float range.

    Non-finite values are returned as they are unless ``positive`` or
    ``nonnegative`` is asked (then they are refused); callers that need a
    finite value check it themselves (the codec raises ``FrameEncodeError``).

    Args:
        value: A real number.
        name: Argument name, for the message.
        finite: Whether NaN and infinities are refused.
        positive: Whether the value must be finite and > 0.
        nonnegative: Whether the value must be finite and >= 0.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise InvalidArgumentError(name, "a real number", describe(value))
    if isinstance(value, int) and not -_FLOAT_INT_MAX <= value <= _FLOAT_INT_MAX:
        raise InvalidArgumentError(name, "a real number within float range", describe(value))
    if finite or positive or nonnegative:
        return as_float(value, name, positive=positive, nonnegative=nonnegative)
    return float(value)


_FLOAT_INT_MAX = int(np.finfo(np.float64).max)


def as_flag(value: Any, name: str) -> bool:
    """A bool from a Python or numpy bool."""
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidArgumentError(name, "a bool", describe(value))
    return bool(value)
