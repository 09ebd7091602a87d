"""Argument coercion shared by every public entry point.

Each helper turns what a caller passed into a float64 array or a float, or
raises an :class:`InvalidArgumentError` subclass naming the argument.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ._errors import InvalidArgumentError, NonFiniteError, ShapeError
from ._typing import FloatArray

__all__ = ["as_float", "as_float_array", "check_finite", "describe", "readonly"]


def readonly(array: Any) -> Any:
    """A read-only view of ``array``: results never alias writable internal state."""
    view = np.asarray(array).view()
    view.setflags(write=False)
    return view


def describe(value: Any) -> str:
    """Say in a few words what ``value`` is, for error messages."""
    if isinstance(value, np.ndarray):
        return f"array of dtype {value.dtype} and shape {value.shape}"
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{type(value).__name__} {text}"


def as_float_array(
    value: Any,
    name: str,
    *,
    last: int | None = None,
    finite: bool = True,
    expected: str | None = None,
) -> FloatArray:
    """Coerce ``value`` to a float64 array.

    Args:
        value: Anything array-like of real numbers.
        name: Argument name, used in error messages.
        last: Required length of the last axis, or None for any shape.
        finite: Whether NaN and infinities are refused.
        expected: Words for the expected value, for the message.

    Returns:
        A float64 array; a view of ``value`` when no conversion was needed.

    Raises:
        InvalidArgumentError: ``value`` is not real numbers (str, complex,
            bool, object, ragged lists).
        ShapeError: the last axis is not ``last`` long.
        NonFiniteError: ``finite`` and ``value`` holds NaN or an infinity.
    """
    shape_words = f"shape (..., {last})" if last is not None else "an array"
    want = expected or f"real numbers of {shape_words}"
    if isinstance(value, (str, bytes)):
        raise InvalidArgumentError(name, want, describe(value))
    try:
        array = np.asarray(value)
    except (ValueError, TypeError) as exc:  # ragged or unconvertible
        raise InvalidArgumentError(name, want, f"{describe(value)} ({exc})") from exc
    if array.dtype.kind not in "iuf":
        raise InvalidArgumentError(name, want, describe(array))
    if last is not None and (array.ndim == 0 or array.shape[-1] != last):
        raise ShapeError(name, want, f"shape {array.shape}")
    array = array.astype(np.float64, copy=False)
    if finite:
        check_finite(array, name)
    return array


def check_finite(array: FloatArray, name: str) -> None:
    """Raise :class:`NonFiniteError` if ``array`` holds NaN or an infinity."""
    if not np.isfinite(array).all():
        bad = np.argwhere(~np.isfinite(array))[0]
        where = tuple(int(i) for i in bad)
        raise NonFiniteError(name, "finite numbers", f"{array[where]!r} at index {where}")


def as_float(
    value: Any,
    name: str,
    *,
    positive: bool = False,
    nonnegative: bool = False,
) -> float:
    """Coerce a real scalar to a finite float.

    Args:
        value: A real number.
        name: Argument name, used in error messages.
        positive: Whether the value must be > 0.
        nonnegative: Whether the value must be >= 0.

    Returns:
        The value as a Python float.

    Raises:
        InvalidArgumentError: not a real scalar, or of the wrong sign.
        NonFiniteError: NaN or infinite.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise InvalidArgumentError(name, "a real number", describe(value))
    number = float(value)
    if not math.isfinite(number):
        raise NonFiniteError(name, "a finite number", repr(number))
    if positive and not number > 0.0:
        raise InvalidArgumentError(name, "a number > 0", repr(number))
    if nonnegative and not number >= 0.0:
        raise InvalidArgumentError(name, "a number >= 0", repr(number))
    return number
