"""The result of an inverse-kinematics solve: angles that certify themselves."""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .._typing import BoolArray, FloatArray
from .._validate import readonly

__all__ = ["IKSolution", "IKStatus"]


class IKStatus(enum.IntEnum):
    """Per-target outcome of the analytic IK (stored as int8).

    ``OK`` and ``SINGULAR`` are solutions (``ok`` is True); the others are not,
    and their ``q`` rows are NaN.
    """

    OK = 0
    """Reached, inside the joint limits."""
    SINGULAR = 1
    """Reached, but on the base axis (x = y = 0), where the waist angle is
    free: theta1 is taken from ``q_near`` (clipped to the limits) or is 0."""
    OUT_OF_REACH = 2
    """The wrist point is farther than l2 + l3 or nearer than |l2 - l3| from
    the shoulder: no real solution."""
    JOINT_LIMIT = 3
    """Solutions exist, but every one has a joint outside its limits."""
    NON_FINITE = 4
    """The target holds NaN or an infinity."""


def scalar_status(code: int) -> np.ndarray:
    """A read-only 0-d int8 array of ``code`` (shared, so cheap)."""
    return _SCALAR_STATUS[code]


@dataclass(frozen=True, eq=False)
class IKSolution:
    """Joint angles for a batch of tool targets, with per-target status.

    Attributes:
        target: Tool positions in the base frame [m], shape ``(..., 3)``.
        q: Joint angles [rad], shape ``(..., n)``; NaN where not ``ok``.
        status: :class:`IKStatus` codes, int8, shape ``(...)``.
        pitch: The wrist constraint theta2 + theta3 + theta4 [rad] solved for.
    """

    target: FloatArray
    q: FloatArray
    status: np.ndarray
    pitch: float = 0.0
    _fk_position: Callable[[FloatArray], FloatArray] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        # Read-only views: no copy of a 1e7 batch, and no way to edit a result.
        for name in ("target", "q", "status"):
            value = getattr(self, name)
            if type(value) is not np.ndarray or value.flags.writeable:
                value = readonly(value)
            object.__setattr__(self, name, value)

    @classmethod
    def _trusted(
        cls,
        target: FloatArray,
        q: FloatArray,
        status: np.ndarray,
        pitch: float,
        fk_position: Callable[[FloatArray], FloatArray],
    ) -> IKSolution:
        """Build from arrays the solver owns and has made read-only (no checks).

        The single-target path costs a few microseconds; the dataclass's
        ``__init__`` and ``__post_init__`` would double it.
        """
        solution = object.__new__(cls)
        solution.__dict__.update(
            target=target, q=q, status=status, pitch=pitch, _fk_position=fk_position
        )
        return solution

    @property
    def ok(self) -> BoolArray:
        """Whether each target was solved (``OK`` or ``SINGULAR``), shape ``(...)``."""
        return np.asarray(self.status <= IKStatus.SINGULAR)

    @property
    def all_ok(self) -> bool:
        """Whether every target was solved."""
        return bool(np.all(self.status <= IKStatus.SINGULAR))

    @cached_property
    def residual(self) -> FloatArray:
        """``|FK(q) - target|`` [m], shape ``(...)``, NaN where not ``ok``.

        Computed on first access by the arm's forward kinematics, independent
        of the formulas that solved the targets.
        """
        if self._fk_position is None:
            raise AttributeError("this IKSolution was built without an arm to check it")
        position = self._fk_position(np.where(self.ok[..., None], self.q, 0.0))
        with np.errstate(over="ignore", invalid="ignore"):  # rows not ok: inf or NaN
            error = np.linalg.norm(position - self.target, axis=-1)
        result: FloatArray = readonly(np.where(self.ok, error, np.nan))
        return result


def _make_scalar(code: int) -> np.ndarray:
    value = np.array(code, dtype=np.int8)
    value.setflags(write=False)
    return value


_SCALAR_STATUS = tuple(_make_scalar(int(code)) for code in IKStatus)
