"""The result of an inverse-kinematics solve: angles that certify themselves."""

from __future__ import annotations

import enum
import math
import operator
import warnings
from collections.abc import Callable, Iterator
from typing import Any, Self, TypeVar

import numpy as np

from .._core.ik import (
    STATUS_JOINT_LIMIT,
    STATUS_NON_FINITE,
    STATUS_OK,
    STATUS_OUT_OF_REACH,
    STATUS_SINGULAR,
)
from .._errors import BatchIndexError, InvalidArgumentError, NonFiniteError, ShapeError
from .._typing import BoolArray, FloatArray, Int8Array
from .._validate import as_float_array, check_finite, describe, sealed

__all__ = [
    "CucumberIKSolution",
    "IKSolution",
    "IKStatus",
    "pitch_of",
    "plain_batch",
]


class IKStatus(enum.IntEnum):
    """Per-target outcome of every IK solver (stored as int8).

    ``OK`` and ``SINGULAR`` are solutions (``ok`` is True); the others are not,
    and their ``q`` rows are NaN. The codes are the compiled core's
    (src/core/common/status.hpp, exported as ``_core.ik.STATUS_<NAME>``): defined once,
    in C++, and read here.
    """

    OK = STATUS_OK
    """Reached, inside the joint limits."""
    SINGULAR = STATUS_SINGULAR
    """Reached, but on the base axis (x = y = 0), where the waist angle is
    free: theta1 is taken from ``q_near`` (clipped to the limits) or is 0."""
    OUT_OF_REACH = STATUS_OUT_OF_REACH
    """The wrist point is farther than l2 + l3 or nearer than |l2 - l3| from
    the shoulder: no real solution (the numerical IK: its budget ran out)."""
    JOINT_LIMIT = STATUS_JOINT_LIMIT
    """Solutions exist, but every one has a joint outside its limits (the
    numerical IK: its best start ended on the limit of a joint that moves the
    frame)."""
    NON_FINITE = STATUS_NON_FINITE
    """The target holds NaN or an infinity."""


_NAMES = np.array([code.name for code in IKStatus])
_NAMES.setflags(write=False)
_LAST_CODE = int(max(IKStatus))
_SOLVED = int(IKStatus.SINGULAR)  # codes up to this one are solutions


def _is_sealed(value: Any) -> bool:
    """Whether ``value`` is a read-only array that nothing can make writable again.

    A read-only array over a ``bytes`` object, or a read-only view (of a view...)
    of one: the closed form's plain batch makes its arrays so, and
    :func:`cukekin._validate.sealed` does (numpy never makes an array over an
    immutable buffer writable). A view of a read-only array that owns its data is
    not: that owner takes ``setflags(write=True)`` through ``value.base``.
    """
    link: object = value
    while type(link) is np.ndarray:
        if link.flags.writeable:
            return False
        link = link.base
    return type(link) is bytes and link is not value


def _frozen(value: Any, name: str, dtype: type) -> np.ndarray:
    """A sealed copy of ``value``: a result never aliases a caller's buffer.

    (A caller's read-only array is copied too: an array that owns its data can be
    made writable again. The solvers' own arrays reach :func:`_fill` through
    :meth:`IKSolution.of_kernel` instead, uncopied.)
    """
    if dtype is not np.int8:
        return sealed(as_float_array(value, name, finite=False))
    # Status codes: integers only (a float, bool or string is never rounded into a code).
    codes = value if isinstance(value, np.ndarray) else _as_array(value, name)
    if codes.dtype.kind not in "iu":
        raise InvalidArgumentError(name, "integer IKStatus codes", describe(value))
    if codes.size and not (int(codes.min()) >= 0 and int(codes.max()) <= _LAST_CODE):
        raise InvalidArgumentError(name, "IKStatus codes", describe(value))
    return sealed(np.asarray(codes, dtype=np.int8))


def _as_array(value: Any, name: str) -> np.ndarray:
    try:
        return np.asarray(value)
    except (ValueError, TypeError, OverflowError) as exc:  # ragged, or ints beyond int64
        raise InvalidArgumentError(name, "integer IKStatus codes", describe(value)) from exc


_S = TypeVar("_S", bound="IKSolution")


def _fill(
    solution: _S,
    code: int,
    target: Any,
    q: Any,
    status: Any,
    pitch: Any,
    fk_position: Callable[[FloatArray], FloatArray] | None,
) -> _S:
    """The one place in Python an :class:`IKSolution`'s slots are set: every construction ends here.

    (But one: the closed form's one-target entry, ``Solver.point_function``
    (src/core/bindings/ik.cpp), makes its :class:`CucumberIKSolution` in C and sets
    these slots as this does for a single target: tests/test_single_ik.py holds the two
    to the same objects.)

    ``code`` is a single target's status (``target`` and ``q`` tuples of floats,
    ``status`` None), or -1 for a batch (``target``, ``q`` and ``status`` sealed
    arrays). The callers have checked the values (``__init__``) or made them
    (the kernels' fronts).
    """
    solution._code = code
    solution._target = target
    solution._q = q
    solution._status = status
    solution._pitch = pitch
    solution._fk_position = fk_position
    solution._residual = None
    return solution


_new = object.__new__


def pitch_of(solution: IKSolution) -> Any:
    """The pitch [rad] ``solution`` was solved for (a float, or an array of the batch's shape).

    Without :attr:`IKSolution.pitch`'s deprecation warning, for the closed form's
    explanation of a generic solution: silencing it with ``warnings.catch_warnings``
    would change every thread's warning filters for the while.

    Args:
        solution: Any IKSolution.
    """
    return solution._pitch


def plain_batch(
    arrays: tuple[FloatArray, FloatArray, Int8Array],
    pitch: float,
    fk_position: Callable[[FloatArray], FloatArray] | None,
) -> CucumberIKSolution:
    """The batch solution of the arrays the closed form's ``Solver.solve_plain`` made.

    Args:
        arrays: ``(target, q, status)``: new sealed arrays of shapes ``(..., 3)`` [m],
            ``(..., 4)`` [rad] and ``(...)``, as the kernel makes them (kept, not checked).
        pitch: The float pitch [rad] they were solved for.
        fk_position: The arm's forward kinematics, for the residual.

    Returns:
        The :class:`CucumberIKSolution`, built through :func:`_fill`.
    """
    target, q, status = arrays
    return _fill(_new(CucumberIKSolution), -1, target, q, status, pitch, fk_position)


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
        pitch: The cucumber arm's wrist constraint theta2 + theta3 + theta4 [rad]
            solved for, a float or one per target (shape ``(...)``): read it from a
            :class:`CucumberIKSolution` (:attr:`pitch` here is deprecated).
        fk_position: Tool positions [m] of joint angles, the arm's independent
            forward kinematics for :attr:`residual`; None: no residual.

    Raises:
        InvalidArgumentError: a status code is not an :class:`IKStatus`.
    """

    __slots__ = ("_code", "_fk_position", "_pitch", "_q", "_residual", "_status", "_target")
    _code: int  # a single target's status, or -1 for a batch
    _target: Any  # a tuple of floats (one target, until first use) or a sealed array
    _q: Any
    _status: Any  # None (one target, until first use) or a sealed int8 array
    _pitch: float | FloatArray
    _fk_position: Callable[[FloatArray], FloatArray] | None
    _residual: FloatArray | None

    def __init__(
        self,
        target: Any,
        q: Any,
        status: Any,
        pitch: float | FloatArray = 0.0,
        fk_position: Callable[[FloatArray], FloatArray] | None = None,
    ) -> None:
        if type(status) is int:
            # One target: plain floats, its arrays built on first use.
            if not (
                type(target) is tuple
                and type(q) is tuple
                and len(target) == 3
                and len(q) == 4
                and all(type(v) is float for v in (*target, *q))
                and type(pitch) is float
                and 0 <= status <= _LAST_CODE
            ):
                raise InvalidArgumentError(
                    "status",
                    "an int code only with target (3 floats), q (4 floats) and a float pitch",
                    repr(status),
                )
            if status <= _SOLVED and not all(math.isfinite(v) for v in q):
                raise NonFiniteError(
                    "q", "finite angles when the status is OK or SINGULAR", repr(q)
                )
            _fill(self, status, target, q, None, pitch, fk_position)
            return
        kept = pitch if type(pitch) is float else _frozen(pitch, "pitch", np.float64)
        points = _frozen(target, "target", np.float64)
        angles = _frozen(q, "q", np.float64)
        codes = _frozen(status, "status", np.int8)
        # One reduction: negative codes are >= 128 as uint8.
        if codes.size and int(codes.view(np.uint8).max()) > _LAST_CODE:
            raise InvalidArgumentError("status", "IKStatus codes", f"{codes!r}")
        if points.shape[:-1] != codes.shape and not (
            points.shape[-2:] == (4, 4) and points.shape[:-2] == codes.shape
        ):  # positions or poses
            raise ShapeError(
                "target",
                f"shape (*status.shape, 3) or (*status.shape, 4, 4), status {codes.shape}",
                f"{points.shape}",
            )  # fmt: skip
        if isinstance(kept, np.ndarray):
            if kept.shape not in (codes.shape, codes.shape[:-1]):  # per target, or per branch row
                raise ShapeError(
                    "pitch", f"a float or the status's shape {codes.shape}", f"{kept.shape}"
                )
            check_finite(kept, "pitch")
        _fill(self, -1, points, angles, codes, kept, fk_position)
        self._check_q(copied=True)

    @classmethod
    def of_kernel(
        cls: type[Self],
        target: FloatArray,
        q: FloatArray,
        status: Int8Array,
        pitch: float | FloatArray,
        fk_position: Callable[[FloatArray], FloatArray] | None,
    ) -> Self:
        """A batch solution of the arrays the closed-form kernel has just written.

        Semi-public: the constructor of the library's own solvers (``cukekin.ik``'s
        closed form), which vouch for the arrays; anything else builds an
        :class:`IKSolution` by its constructor, which checks them.

        ``q`` and ``status`` must be new arrays that nothing else holds, sealed as
        :func:`cukekin._validate.sealed` does, their shapes agreeing, the codes
        valid and ``q`` finite in exactly the solved rows, as the kernel makes
        them; an array ``pitch`` the same. They are kept as they are, not checked
        again (the checks cost several times a small batch's solve). ``target`` is
        kept if it is sealed so, else copied.
        """
        kept = target if _is_sealed(target) else sealed(np.asarray(target))
        return _fill(_new(cls), -1, kept, q, status, pitch, fk_position)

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
            self._target = sealed(np.array(self._target))
        result: FloatArray = self._target
        return result

    @property
    def q(self) -> FloatArray:
        """Joint angles [rad], shape ``(..., n)``; NaN where not ``ok``."""
        if type(self._q) is tuple:
            self._q = sealed(np.array(self._q))
        result: FloatArray = self._q
        return result

    @property
    def status(self) -> Int8Array:
        """:class:`IKStatus` codes, int8, shape ``(...)``."""
        if self._status is None:
            self._status = sealed(np.array(self._code, dtype=np.int8))
        result: Int8Array = self._status
        return result

    @property
    def pitch(self) -> float | FloatArray:
        """Deprecated: the cucumber arm's wrist pitch; read it from a :class:`CucumberIKSolution`.

        (What the cucumber arm's :meth:`~cukekin.CucumberArm.ik` returns; any other
        solver's pitch is 0.0.)
        """
        warnings.warn(
            "IKSolution.pitch is deprecated: the wrist pitch is the cucumber arm's, read it "
            "from the CucumberIKSolution its ik returns",
            DeprecationWarning,
            stacklevel=2,
        )
        return self._pitch

    @property
    def status_names(self) -> np.ndarray:
        """The statuses by name (``"OK"``, ``"OUT_OF_REACH"``, ...), str, shape ``(...)``."""
        names: np.ndarray = sealed(_NAMES[self.status])
        return names

    @property
    def ok(self) -> BoolArray:
        """Whether each target was solved (``OK`` or ``SINGULAR``), shape ``(...)``."""
        if self._code >= 0:
            one: BoolArray = np.array(self._code <= _SOLVED, dtype=np.bool_)
            return sealed(one)
        status: Int8Array = self._status
        return sealed(status <= _SOLVED)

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
            self._residual = sealed(np.asarray(np.where(ok, error, np.nan)))
        return self._residual

    def __repr__(self) -> str:
        if self._code >= 0:
            # Tuples, or the arrays built from them on first use: floats either way.
            q = ", ".join(repr(float(v)) for v in self._q)
            target = ", ".join(repr(float(v)) for v in self._target)
            status = IKStatus(self._code).name
            return (
                f"{type(self).__name__}(status={status}, q=({q}), target=({target}), "
                f"pitch={self._pitch!r})"
            )
        names = np.array2string(self.status_names, separator=", ", threshold=12)
        names = names.replace("'", "")
        q = np.array2string(self.q, separator=", ", threshold=24)
        pitch = self._pitch if isinstance(self._pitch, float) else f"array{self._pitch.shape}"
        return f"{type(self).__name__}(status={names}, q={q}, pitch={pitch})"

    def __len__(self) -> int:
        """Targets along the first batch axis.

        Raises:
            TypeError: a single target's solution (no batch axis), as numpy's 0-d arrays.
        """
        if self.status.ndim == 0:
            raise TypeError(f"len() of a single target's {type(self).__name__}")
        return int(self.status.shape[0])

    def __getitem__(self, index: int) -> IKSolution:
        """Row ``index`` of the first batch axis, as a result of the same class.

        Args:
            index: An integer (negative counts from the end).

        Returns:
            The solution of those targets (a single target's for a 1-D batch).

        Raises:
            BatchIndexError: ``index`` is not an integer inside the batch (an
                ``IndexError`` too, so iteration stops at the end).
        """
        size = len(self)
        if isinstance(index, (bool, np.bool_)) or not isinstance(index, (int, np.integer)):
            raise BatchIndexError("index", f"an integer in [-{size}, {size})", describe(index))
        row = operator.index(index)
        if not -size <= row < size:
            raise BatchIndexError("index", f"an integer in [-{size}, {size})", repr(row))
        return self._row(row)

    def __iter__(self) -> Iterator[IKSolution]:
        """The rows of the first batch axis (``solution[0]``, ``solution[1]``, ...)."""
        return (self._row(row) for row in range(len(self)))

    def _row(self, row: int) -> IKSolution:
        pitch = self._pitch if isinstance(self._pitch, float) else self._pitch[row]
        return type(self)(self.target[row], self.q[row], self.status[row], pitch, self._fk_position)

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle (and deep-copy) through the constructor, so the copy is sealed too.

        The arm's forward kinematics is not pickled: the residual is, computed
        now where it can be.
        """
        residual = None if self._fk_position is None else self.residual
        if residual is None:
            residual = self._residual
        state: tuple[Any, ...]
        if self._code >= 0:  # one target: its plain form, not a 0-d batch
            target = tuple(float(v) for v in self._target)
            q = tuple(float(v) for v in self._q)
            state = (type(self), target, q, self._code, float(self._pitch), residual)
        else:
            state = (type(self), self.target, self.q, self.status, self._pitch, residual)
        return (_restored, state)


def _restored(
    cls: type[IKSolution],
    target: Any,
    q: Any,
    status: Any,
    pitch: Any,
    residual: Any,
) -> IKSolution:
    """An unpickled :class:`IKSolution`: built (and checked) by its constructor."""
    solution = cls(target, q, status, pitch)
    if residual is not None:
        solution._residual = _frozen(residual, "residual", np.float64)
    return solution


class CucumberIKSolution(IKSolution):
    """The cucumber arm's IK solution: an :class:`IKSolution` with the wrist pitch it held.

    What :meth:`cukekin.CucumberArm.ik`, :meth:`~cukekin.CucumberArm.ik_all` and
    :class:`cukekin.ClosedFormIK` return; the arguments are :class:`IKSolution`'s.
    """

    __slots__ = ()

    @property
    def pitch(self) -> float | FloatArray:
        """The wrist constraint theta2 + theta3 + theta4 [rad], a float or shape ``(...)``."""
        return self._pitch
