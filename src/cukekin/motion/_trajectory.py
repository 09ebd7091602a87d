"""The sampled joint trajectory value: times, angles, velocities, accelerations."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._errors import ShapeError
from .._typing import FloatArray
from .._validate import readonly

__all__ = ["Trajectory"]


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Sampled joint trajectory (one move, a batch of moves, or a cycle).

    Attributes:
        t: Sample times [s], shape ``(N,)``.
        q: Joint angles [rad], shape ``(N, J)`` or ``(B, N, J)``.
        dq: Joint velocities [rad/s], same shape as ``q``.
        ddq: Joint accelerations [rad/s^2], same shape as ``q``.

    The arrays are read-only views.
    """

    t: FloatArray
    q: FloatArray
    dq: FloatArray
    ddq: FloatArray

    def __post_init__(self) -> None:
        t = np.asarray(self.t)
        if t.ndim != 1:
            raise ShapeError("t", "shape (N,)", f"shape {t.shape}")
        shape = np.shape(self.q)
        if len(shape) < 2 or shape[-2] != t.shape[0]:
            raise ShapeError("q", f"shape (..., {t.shape[0]}, J)", f"shape {shape}")
        for name in ("dq", "ddq"):
            if np.shape(getattr(self, name)) != shape:
                raise ShapeError(
                    name, f"shape {shape} like q", f"shape {np.shape(getattr(self, name))}"
                )
        for name in ("t", "q", "dq", "ddq"):
            object.__setattr__(self, name, readonly(getattr(self, name)))

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return int(self.t.shape[0])

    @property
    def n_joints(self) -> int:
        """Number of joints J."""
        return int(self.q.shape[-1])

    def peak_velocity(self) -> FloatArray:
        """Largest ``|dq|`` over the samples [rad/s], shape ``(..., J)``."""
        return np.asarray(np.abs(self.dq).max(axis=-2))

    def peak_acceleration(self) -> FloatArray:
        """Largest ``|ddq|`` over the samples [rad/s^2], shape ``(..., J)``."""
        return np.asarray(np.abs(self.ddq).max(axis=-2))
