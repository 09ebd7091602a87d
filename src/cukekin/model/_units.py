"""Values that cannot be meant in SI: a unit slip caught where an arm is described.

An arm's description holds metres and radians. A link 200 long or a twist of 90
is almost surely millimetres or degrees typed by mistake: no arm this library
drives has a link over :data:`MAX_LINK_LENGTH`, and a D-H angle beyond 2 pi means
the same as one within it. Both are refused with the value converted in the
message, so the fix is one edit away.
"""

from __future__ import annotations

import math

from .._errors import InvalidArgumentError

__all__ = ["MAX_LINK_LENGTH", "check_angle", "check_length"]

MAX_LINK_LENGTH = 10.0
"""[m] The longest link length or offset an arm description may hold."""

_FULL_TURN = 2.0 * math.pi * (1.0 + 1e-12)  # 2 pi as written in a file passes


def check_length(value: float, name: str) -> float:
    """``value`` [m] if ``|value| <= MAX_LINK_LENGTH``, else a unit slip (mm?) refused.

    Args:
        value: A finite length [m].
        name: Argument name for the message.

    Returns:
        ``value``.

    Raises:
        InvalidArgumentError: it is longer (the message suggests millimetres).
    """
    if abs(value) > MAX_LINK_LENGTH:
        raise InvalidArgumentError(
            name,
            f"a length in metres, at most {MAX_LINK_LENGTH:g} m (if {value!r} is in mm, "
            f"pass {value / 1000.0!r})",
            repr(value),
        )
    return value


def check_angle(value: float, name: str) -> float:
    """``value`` [rad] if ``|value| <= 2 pi``, else a unit slip (degrees?) refused."""
    if abs(value) > _FULL_TURN:
        raise InvalidArgumentError(
            name,
            f"an angle in radians within [-2 pi, 2 pi] (if {value!r} is in degrees, pass "
            f"math.radians({value!r}) = {math.radians(value)!r})",
            repr(value),
        )
    return value
