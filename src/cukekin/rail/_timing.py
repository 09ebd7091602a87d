"""Durations of rest-to-rest joint moves in closed form, batched: the planner's edge costs.

``"time-optimal"``: every joint on its acceleration-limited (bang-coast-bang)
profile, the move as long as its slowest joint (the library's
:func:`~cukekin.motion._profile.rest_profile` without a jerk limit);
``"cycloid"``: the paper's cycloid, ``T >= max(2 d / vmax, sqrt(2 pi d / amax))``
per joint (:func:`cukekin.min_duration`).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._typing import FloatArray

__all__ = ["MoveLaw", "move_time"]

MoveLaw = Literal["time-optimal", "cycloid"]


def move_time(distance: FloatArray, vmax: FloatArray, amax: FloatArray, law: MoveLaw) -> FloatArray:
    """The shortest duration [s] of rest-to-rest moves over ``distance`` (per joint, ``(..., n)``).

    Args:
        distance: Joint distances [rad], shape ``(..., n)`` (signs ignored).
        vmax: Velocity limits [rad/s] > 0, shape ``(n,)``.
        amax: Acceleration limits [rad/s^2] > 0, shape ``(n,)``.
        law: ``"time-optimal"`` or ``"cycloid"``.

    Returns:
        The slowest joint's duration, shape ``(...)``.
    """
    d = np.abs(distance)
    if law == "cycloid":
        per_joint = np.maximum(2.0 * d / vmax, np.sqrt(2.0 * np.pi * d / amax))
    else:
        cruise = d * amax > vmax * vmax  # reaches vmax: accelerate, cruise, brake
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            per_joint = np.where(cruise, d / vmax + vmax / amax, 2.0 * np.sqrt(d / amax))
    out: FloatArray = per_joint.max(axis=-1) if per_joint.shape[-1] else np.zeros(d.shape[:-1])
    return out
