"""The result of an inverse-kinematics solve: angles that certify themselves."""

from __future__ import annotations

import enum
from collections.abc import Callable
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError, NonFiniteError, ShapeError
from .._typing import BoolArray, FloatArray, Int8Array
from .._validate import as_float_array, describe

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


_NAMES = np.array([code.name for code in IKStatus])
_NAMES.setflags(write=False)
_LAST_CODE = int(max(IKStatus))
_SOLVED = int(IKStatus.SINGULAR)  # codes up to this one are solutions


def _is_sealed(value: Any) -> bool:
    """Whether ``value`` is a read-only view of a read-only array that owns its data."""
    base = value.base if type(value) is np.ndarray else None
    return (
        type(base) is np.ndarray
        and base.base is None
        and not base.flags.writeable
        and not value.flags.writeable
    )


def _frozen(value: Any, name: str, dtype: type) -> np.ndarray:
    """``value`` as a read-only array no caller can write through.

    An array the solver made (a read-only view of a read-only array that owns its
    data) is kept as it is; anything else is copied first, so a result never
    aliases a caller's buffer.
    """
    if _is_sealed(value) and value.dtype == dtype:
        kept: np.ndarray = value
        return kept
    if dtype is not np.int8:
        return _seal(np.array(as_float_array(value, name, finite=False)))
    # Status codes: integers only (a float, bool or string is never rounded into a code).
    codes = value if isinstance(value, np.ndarray) else _as_array(value, name)
    if codes.dtype.kind not in "iu":
        raise InvalidArgumentError(name, "integer IKStatus codes", describe(value))
    if codes.size and not (int(codes.min()) >= 0 and int(codes.max()) <= _LAST_CODE):
        raise InvalidArgumentError(name, "IKStatus codes", describe(value))
    return _seal(np.array(codes, dtype=np.int8))


def _as_array(value: Any, name: str) -> np.ndarray:
    try:
        return np.asarray(value)
    except (ValueError, TypeError, OverflowError) as exc:  # ragged, or ints beyond int64
        raise InvalidArgumentError(name, "integer IKStatus codes", describe(value)) from exc


def _seal(owned: np.ndarray) -> np.ndarray:
    """A read-only view of ``owned``, which is made read-only too (so the view stays so)."""
    owned.setflags(write=False)
    view = owned.view()
    view.setflags(write=False)
    return view


class IKSolution:
    """Joint angles for a batch of tool targets, with per-target status.

    Immutable: every attribute is a read-only property and the arrays it hands out are
    read-only copies it owns (never views of the caller's buffers). A single
    target's solution keeps plain floats and builds its arrays on first use, so
    one solve costs little.

    Args:
        target: Tool positions in the base frame [m], shape ``(..., 3)``.
        q: Joint angles [rad], shape ``(..., n)``; NaN where not ``ok``.
        status: :class:`IKStatus` codes, shape ``(...)`` (an int for one target).
        pitch: The wrist constraint theta2 + theta3 + theta4 [rad] solved for:
            a float, or one per target (shape ``(...)``).
        fk_position: Tool positions [m] of joint angles, the arm's independent
            forward kinematics for :attr:`residual`; None: no residual.

    Raises:
        InvalidArgumentError: a status code is not an :class:`IKStatus`.
    """

    __slots__ = ("_code", "_fk_position", "_pitch", "_q", "_residual", "_status", "_target")

    def __init__(
        self,
        target: Any,
        q: Any,
        status: Any,
        pitch: float | FloatArray = 0.0,
        fk_position: Callable[[FloatArray], FloatArray] | None = None,
    ) -> None:
        self._fk_position = fk_position
        self._residual: FloatArray | None = None
        if type(status) is int:
            # One target: plain floats, its arrays built on first use.
            if not (
                type(target) is tuple
                and type(q) is tuple
                and len(target) == 3
                and len(q) == 4
                and type(pitch) is float
                and 0 <= status <= _LAST_CODE
            ):
                raise InvalidArgumentError(
                    "status",
                    "an int code only with target (3 floats), q (4 floats) and a float pitch",
                    repr(status),
                )
            self._code = status
            self._pitch: float | FloatArray = pitch
            self._target: Any = target
            self._q: Any = q
            self._status: Any = None
            return
        self._pitch = pitch if type(pitch) is float else _frozen(pitch, "pitch", np.float64)
        self._code = -1
        self._target = _frozen(target, "target", np.float64)
        self._q = _frozen(q, "q", np.float64)
        self._status = _frozen(status, "status", np.int8)
        # One reduction: negative codes are >= 128 as uint8.
        if self._status.size and int(self._status.view(np.uint8).max()) > _LAST_CODE:
            raise InvalidArgumentError("status", "IKStatus codes", f"{self._status!r}")
        # Arrays a solver sealed (kept as they are) hold its own checked rows; anything
        # copied from a caller is checked here.
        self._check_q(copied=self._q is not q or self._status is not status)

    @classmethod
    def _of_kernel(
        cls,
        target: FloatArray,
        q: FloatArray,
        status: Int8Array,
        pitch: float | FloatArray,
        fk_position: Callable[[FloatArray], FloatArray] | None,
    ) -> IKSolution:
        """A batch solution of the arrays the closed-form kernel has just written.

        ``q`` and ``status`` must be new arrays that nothing else holds, sealed as
        ``_seal`` does, their shapes agreeing, the codes valid and ``q`` finite in
        exactly the solved rows, as the kernel makes them; an array ``pitch`` the
        same. They are kept as they are, not checked again (the checks cost several
        times a small batch's solve). ``target`` is kept if it is sealed so, else
        copied.
        """
        self = object.__new__(cls)
        self._fk_position = fk_position
        self._residual = None
        self._code = -1
        self._pitch = pitch
        self._target = target if _is_sealed(target) else _seal(np.array(target))
        self._q = q
        self._status = status
        return self

    def _check_q(self, *, copied: bool) -> None:
        """``q`` is ``(*status.shape, n)`` and, if ``copied``, finite in every solved row."""
        q, status = self._q, self._status
        if q.ndim != status.ndim + 1 or q.shape[:-1] != status.shape:
            raise ShapeError(
                "q", f"shape (*status.shape, n), status of shape {status.shape}", f"{q.shape}"
            )
        if copied and not np.isfinite(q).all():  # the rows only if something is not finite
            finite = np.isfinite(q).all(axis=-1)
            bad = ~finite & (status <= _SOLVED)
            if bad.any():
                row = tuple(int(i) for i in np.argwhere(bad)[0])
                raise NonFiniteError(
                    "q",
                    "finite angles in every row whose status is OK or SINGULAR",
                    f"{q[row].tolist()} at index {row}",
                )

    @property
    def target(self) -> FloatArray:
        """Tool positions in the base frame [m], shape ``(..., 3)``."""
        if type(self._target) is tuple:
            self._target = _seal(np.array(self._target))
        result: FloatArray = self._target
        return result

    @property
    def q(self) -> FloatArray:
        """Joint angles [rad], shape ``(..., n)``; NaN where not ``ok``."""
        if type(self._q) is tuple:
            self._q = _seal(np.array(self._q))
        result: FloatArray = self._q
        return result

    @property
    def status(self) -> Int8Array:
        """:class:`IKStatus` codes, int8, shape ``(...)``."""
        if self._status is None:
            self._status = _seal(np.array(self._code, dtype=np.int8))
        result: Int8Array = self._status
        return result

    @property
    def pitch(self) -> float | FloatArray:
        """The wrist constraint theta2 + theta3 + theta4 [rad], a float or shape ``(...)``."""
        return self._pitch

    @property
    def status_names(self) -> np.ndarray:
        """The statuses by name (``"OK"``, ``"OUT_OF_REACH"``, ...), str, shape ``(...)``."""
        names: np.ndarray = _seal(_NAMES[self.status])
        return names

    @property
    def ok(self) -> BoolArray:
        """Whether each target was solved (``OK`` or ``SINGULAR``), shape ``(...)``."""
        if self._code >= 0:
            return np.asarray(self._code <= _SOLVED)
        return np.asarray(self._status <= _SOLVED)

    @property
    def all_ok(self) -> bool:
        """Whether every target was solved."""
        if self._code >= 0:
            return self._code <= _SOLVED
        return bool(self._status.size == 0 or self._status.max() <= _SOLVED)

    @property
    def residual(self) -> FloatArray:
        """``|FK(q) - target|`` [m], shape ``(...)``, NaN where not ``ok``.

        Computed on first access by the arm's forward kinematics, independent
        of the formulas that solved the targets.

        Raises:
            AttributeError: the solution was built without ``fk_position``.
        """
        if self._residual is None:
            if self._fk_position is None:
                raise AttributeError("this IKSolution was built without an arm to check it")
            ok = self.ok
            position = self._fk_position(np.where(ok[..., None], self.q, 0.0))
            with np.errstate(over="ignore", invalid="ignore"):  # rows not ok: inf or NaN
                error = np.linalg.norm(position - self.target, axis=-1)
            self._residual = _seal(np.asarray(np.where(ok, error, np.nan)))
        return self._residual

    def __repr__(self) -> str:
        if self._code >= 0:
            # Tuples, or the arrays built from them on first use: floats either way.
            q = ", ".join(repr(float(v)) for v in self._q)
            target = ", ".join(repr(float(v)) for v in self._target)
            status = IKStatus(self._code).name
            return f"IKSolution(status={status}, q=({q}), target=({target}), pitch={self._pitch!r})"
        names = np.array2string(self.status_names, separator=", ", threshold=12)
        names = names.replace("'", "")
        q = np.array2string(self.q, separator=", ", threshold=24)
        pitch = self._pitch if isinstance(self._pitch, float) else f"array{self._pitch.shape}"
        return f"IKSolution(status={names}, q={q}, pitch={pitch})"
