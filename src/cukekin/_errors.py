"""The exceptions cukekin raises.

Policy:

* Every error cukekin raises on purpose is a :class:`CukekinError`, a direct
  subclass of :class:`Exception`: ``except CukekinError`` catches all of
  them, and a bus failure or an unreachable target is never mistaken for a
  bad value.
* Only the bad-argument family is also a :class:`ValueError`:
  :class:`InvalidArgumentError` and its subclasses :class:`ShapeError`,
  :class:`NonFiniteError` and :class:`BatchIndexError` (also an
  ``IndexError``) (the caller passed a wrong value: ``except ValueError``
  keeps working for callers that do not know this library).
  Outcomes and states of the world are not ValueErrors: a joint outside its
  limits (:class:`JointLimitError`), a target no configuration reaches
  (:class:`UnreachableTarget`, and its subclass :class:`IKNotConverged`, a
  numerical IK that did not converge: out of reach is an ``UnreachableTarget``
  whatever solver said it), a missing frame or dependency, and the CAN
  errors (:class:`FrameEncodeError`, :class:`JointsSilent`,
  :class:`JointFault`, :class:`BusError`).
* Each subclass carries its data as attributes (the argument, the joint, the
  limits, the residual, the streaming report) and its message names the
  argument and what was expected, or lists the valid choices, or says how to
  fix it.
* Constructors never raise: data that cannot be coerced to the attribute's
  type is stored as NaN (numbers), -1 (counts and codes), ``()`` (tuples) or
  None (optional values), and the message shows what was given.
* Exceptions of dependencies (Pinocchio's Boost.Python errors, numpy's
  conversion errors, ``OverflowError``, cantools' encode and decode errors,
  python-can's bus errors) are caught at the boundary where cukekin calls
  them and re-raised as one of these, chained with ``from`` so the original
  stays visible in a traceback. Arguments are validated (``cukekin._validate``)
  before they reach a dependency.
* Batch entry points never raise for a bad row: that row gets a status code.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from typing import Protocol

import numpy as np

from ._typing import ArrayLike

__all__ = [
    "BatchIndexError",
    "BusError",
    "CukekinError",
    "FrameEncodeError",
    "FrameNotFound",
    "IKNotConverged",
    "InvalidArgumentError",
    "JointFault",
    "JointLimitError",
    "JointsSilent",
    "MissingDependency",
    "NonFiniteError",
    "PlanningFailed",
    "ShapeError",
    "StreamReportLike",
    "UnreachableTarget",
    "quantities",
    "quantity",
]


class StreamReportLike(Protocol):
    """What the CAN errors need of a streaming report (``cukekin.canbus.StreamReport``)."""

    @property
    def frames_planned(self) -> int:
        """Set-points to send."""

    @property
    def frames_sent(self) -> int:
        """Set-points sent, each a complete frame of all joints."""

    @property
    def completed(self) -> bool:
        """Whether every set-point was sent."""


def _shown(value: object, spec: str = "") -> str:
    """``format(value, spec)``, else a short repr: messages never fail."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 64:
        return f"<int of {value.bit_length()} bits>"
    try:
        if spec and isinstance(value, (int, float, np.integer, np.floating)):
            return format(value, spec)
        text = repr(value)
    except Exception:
        text = f"<unprintable {type(value).__name__}>"
    return text if len(text) <= 80 else text[:77] + "..."


def quantity(value: object, unit: str = "", digits: int = 6) -> str:
    """A number for a message: ``digits`` significant digits, no float noise, no ``-0``.

    ``quantity(0.433 - 0.2846, "m")`` is ``"0.1484 m"``, not ``0.14839999999999998``;
    infinities and NaN read ``inf``, ``-inf``, ``nan``; anything else is shown as
    :func:`repr` would (never raises).

    Args:
        value: A real number.
        unit: Its unit, appended after a space (``"m"``, ``"rad"``), or ``""``.
        digits: Significant digits, 1 to 17.
    """
    if (
        isinstance(value, (bool, np.bool_))
        or not isinstance(value, (int, float, np.integer, np.floating))
        or (isinstance(value, int) and value.bit_length() > 64)
    ):
        text = _shown(value)
    elif isinstance(value, (int, np.integer)) and abs(int(value)) < 10**digits:
        text = str(int(value))
    else:
        number = _real(value)
        text = f"{number:.{digits}g}" if math.isfinite(number) else str(number)
        if text in ("-0", "0"):
            text = "0"
    return f"{text} {unit}" if unit else text


def quantities(values: object, unit: str = "", digits: int = 6) -> str:
    """``(0.75, -0.7, 0) m``: numbers as :func:`quantity`, in parentheses, one unit.

    Args:
        values: Real numbers (a sequence or an array; flattened).
        unit: Their unit, or ``""``.
        digits: Significant digits of each.
    """
    try:
        flat = np.asarray(values, dtype=np.float64).reshape(-1).tolist()
    except Exception:
        return _shown(values)
    text = f"({', '.join(quantity(v, digits=digits) for v in flat)})"
    return f"{text} {unit}" if unit else text


def _apart(value: float, bound: float) -> int:
    """The fewest significant digits (4 to 17) at which ``value`` and ``bound`` print apart."""
    for digits in (4, 6, 9, 12, 17):
        if quantity(value, digits=digits) != quantity(bound, digits=digits):
            return digits
    return 17


def _text(value: object) -> str:
    return value if isinstance(value, str) else _shown(value)


def _real(value: object) -> float:
    """``float(value)``, or NaN when it is not a real number."""
    if isinstance(value, (bool, np.bool_, str, bytes)):
        return math.nan
    try:
        return float(value)  # type: ignore[arg-type]
    except Exception:
        return math.nan


def _count(value: object) -> int:
    """``int(value)`` for an integer, else -1 (unknown)."""
    if isinstance(value, (bool, np.bool_)):
        return -1
    try:
        return operator.index(value)  # type: ignore[arg-type]
    except Exception:
        return -1


def _reals(value: object, size: int | None = None) -> tuple[float, ...]:
    """The numbers in ``value`` (at most 64), else ``()``."""
    if isinstance(value, (str, bytes)):
        return ()
    try:
        array = np.asarray(value)
    except Exception:
        return ()
    if array.dtype.kind not in "iufO" or array.size > 64:
        return ()
    if size is not None and array.size != size:
        return ()
    numbers = tuple(_real(v) for v in array.reshape(-1).tolist())
    return () if any(math.isnan(v) for v in numbers) and array.dtype.kind == "O" else numbers


def _names(value: object) -> tuple[str, ...]:
    if isinstance(value, str):
        return (value,)
    try:
        return tuple(_text(v) for v in value)  # type: ignore[attr-defined]
    except Exception:
        return ()


def _rebuild(cls: type[CukekinError], args: tuple[object, ...], state: dict[str, object]) -> object:
    """Unpickle an error: its message arguments and its attributes, no ``__init__`` call."""
    error = cls.__new__(cls)
    Exception.__init__(error, *args)
    error.__dict__.update(state)
    return error


class CukekinError(Exception):
    """Root of every error cukekin raises.

    Errors pickle with their attributes (a worker process of ``multiprocessing``
    sends them back to its parent), whatever their constructor's signature.
    """

    def __reduce__(self) -> tuple[object, ...]:
        return (_rebuild, (type(self), self.args, dict(self.__dict__)))

    def __str__(self) -> str:
        try:
            return super().__str__()
        except Exception:  # a caller's message object whose __str__ raises: never fail here
            return ", ".join(_shown(arg) for arg in self.args)


class InvalidArgumentError(CukekinError, ValueError):
    """An argument is not what the function expects (also a :class:`ValueError`).

    Attributes:
        argument: Name of the offending argument.
        expected: What was expected, in words.
        got: What was received, in words.
    """

    def __init__(self, argument: str, expected: str, got: str) -> None:
        self.argument = _text(argument)
        self.expected = _text(expected)
        self.got = _text(got)
        super().__init__(f"{self.argument}: expected {self.expected}, got {self.got}")


class ShapeError(InvalidArgumentError):
    """An array argument has the wrong shape."""


class NonFiniteError(InvalidArgumentError):
    """An argument holds NaN or an infinity where finite numbers are needed."""


class BatchIndexError(InvalidArgumentError, IndexError):
    """An index outside a batch result (an ``IndexError`` too: iteration stops there)."""


class JointLimitError(CukekinError):
    """A joint value lies outside the joint's limits.

    Attributes:
        joint: Name of the joint.
        value: The offending value [rad].
        lower: Lower limit [rad].
        upper: Upper limit [rad].
        argument: The parameter that held the value (it heads the message,
            e.g. ``q_start: joint ...``), or None.
    """

    def __init__(
        self, joint: str, value: float, lower: float, upper: float, *, argument: str | None = None
    ) -> None:
        self.joint = _text(joint)
        self.value = _real(value)
        self.lower = _real(lower)
        self.upper = _real(upper)
        self.argument = None if argument is None else _text(argument)
        head = "" if self.argument is None else f"{self.argument}: "
        near = (
            self.lower
            if abs(self.value - self.lower) <= abs(self.value - self.upper)
            else self.upper
        )
        digits = _apart(self.value, near) if math.isfinite(self.value) else 6
        shown = (
            quantity(value, digits=digits)
            if isinstance(value, (int, float, np.integer, np.floating))
            else _shown(value)
        )
        bounds = [
            quantity(v, digits=digits)
            if isinstance(v, (int, float, np.integer, np.floating))
            else _shown(v)
            for v in (lower, upper)
        ]
        degrees = (
            f" ({quantity(math.degrees(self.value), 'deg', max(4, digits - 2))})"
            if math.isfinite(self.value) and abs(self.value) < 1e6
            else ""
        )
        super().__init__(
            f"{head}joint {self.joint!r}: {shown} rad{degrees} is outside its limits "
            f"[{bounds[0]}, {bounds[1]}] rad"
        )


class UnreachableTarget(CukekinError):
    """No joint configuration reaches a target.

    Attributes:
        target: The target position in the base frame [m], a tuple of 3.
        reason: Why, in words.
        joint: The joint whose limit excludes every solution, if a limit is the
            cause, else None.
        limit: ``(lower, upper)`` of that joint [rad], else None.
    """

    def __init__(
        self,
        target: ArrayLike,
        reason: str,
        joint: str | None = None,
        limit: tuple[float, float] | None = None,
    ) -> None:
        self.target = _reals(target)
        self.reason = _text(reason)
        self.joint = None if joint is None else _text(joint)
        pair = _reals(limit, size=2) if limit is not None else ()
        self.limit = (pair[0], pair[1]) if pair else None
        shown = (
            f"({', '.join(quantity(v) for v in self.target)})" if self.target else _shown(target)
        )
        super().__init__(f"target {shown} m is unreachable: {self.reason}")


class IKNotConverged(UnreachableTarget):
    """The numerical IK stopped before reaching its tolerance.

    An :class:`UnreachableTarget`: whatever solver reports it, a target that was
    not reached is caught by ``except UnreachableTarget`` (the numerical IK
    cannot tell "out of reach" from "missed"; its data says how close it got).

    Attributes:
        residual: Norm of the final task error ([m], or mixed [m]/[rad] for
            SE3 targets).
        iterations: Iterations run, over all restarts.
        target: The target's values (a position, or a pose's 16 entries), a
            tuple; ``()`` when not given.
        reason: The message's explanation, in words.
        joint: None (the numerical IK names no joint).
        limit: None.
    """

    def __init__(self, residual: float, iterations: int, target: ArrayLike = ()) -> None:
        self.residual = _real(residual)
        self.iterations = _count(iterations)
        self.target = _reals(target)
        self.joint = None
        self.limit = None
        self.reason = (
            f"numerical IK did not converge: residual {_shown(residual, '.3e')} after "
            f"{_shown(iterations)} iterations; raise max_iterations or restarts, or "
            "check that the target is reachable"
        )
        where = f" (target {self.target})" if self.target else ""
        CukekinError.__init__(self, self.reason + where)


class PlanningFailed(CukekinError):
    """No collision-free path was found (an outcome, not a bad argument).

    Attributes:
        reason: Why, in words (no path within the timeout, a start or goal
            in collision).
        pair: The two shapes in collision when the start or the goal
            collides; on a timeout, the pair nearest most often where the
            planner's steps were refused (what blocks it), or None.
        argument: ``"q_start"`` or ``"q_goal"`` when that end collides, else None.
    """

    def __init__(
        self, reason: str, pair: tuple[str, str] | None = None, *, argument: str | None = None
    ) -> None:
        self.reason = _text(reason)
        names = _names(pair) if pair is not None else ()
        self.pair = (names[0], names[1]) if len(names) == 2 else None
        self.argument = None if argument is None else _text(argument)
        head = "" if self.argument is None else f"{self.argument}: "
        shown = "" if self.pair is None else f" ({self.pair[0]!r} against {self.pair[1]!r})"
        super().__init__(f"{head}planning failed: {self.reason}{shown}")


class FrameNotFound(CukekinError):
    """A frame name is not in the model.

    Attributes:
        frame: The name asked for.
        available: The frames the model has.
        argument: The parameter that named the frame (``"frame"`` unless given;
            another name heads the message, e.g. ``tool_frame: frame ...``).
    """

    def __init__(self, frame: str, available: Sequence[str], *, argument: str = "frame") -> None:
        self.frame = _text(frame)
        self.available = _names(available)
        self.argument = _text(argument)
        head = "" if self.argument == "frame" else f"{self.argument}: "
        super().__init__(
            f"{head}frame {self.frame!r} not in the model; available frames: "
            + ", ".join(self.available)
        )


class MissingDependency(CukekinError):
    """An optional dependency is not installed.

    Attributes:
        package: The missing distribution.
        extra: The cukekin extra that brings it ("" for a required one).
        command: The ``pip install`` line that brings it.
    """

    def __init__(self, package: str, extra: str, command: str | None = None) -> None:
        self.package = _text(package)
        self.extra = _text(extra)
        self.command = (
            _text(command) if command is not None else f"pip install cukekin[{self.extra}]"
        )
        super().__init__(f"{self.package} is needed for this; install it with `{self.command}`")


class FrameEncodeError(CukekinError):
    """A value cannot be put in a CAN frame: out of the signal's range or not finite.

    Raised before anything is sent.

    Attributes:
        signal: The DBC signal (``theta1`` .. ``theta4`` for set-points).
        value: The offending value, in the signal's unit (deg for angles).
        minimum: Smallest encodable value.
        maximum: Largest encodable value.
        sample: Index of the offending set-point in a trajectory, or None.
    """

    def __init__(
        self, signal: str, value: float, minimum: float, maximum: float, sample: int | None = None
    ) -> None:
        self.signal = _text(signal)
        self.value = _real(value)
        self.minimum = _real(minimum)
        self.maximum = _real(maximum)
        self.sample = None if sample is None else _count(sample)
        where = "" if sample is None else f" at sample {_shown(sample)}"
        super().__init__(
            f"signal {self.signal!r}{where}: {_shown(value)} is outside the encodable range "
            f"[{_shown(minimum)}, {_shown(maximum)}] (or not finite); nothing was sent"
        )


class JointsSilent(CukekinError):
    """Joint controllers did not answer in time.

    Attributes:
        joints: Names of the joints that stayed silent.
        timeout: How long was waited [s].
        report: The streaming report up to the stop, if it happened mid-stream.
    """

    def __init__(
        self, joints: Sequence[str], timeout: float, report: StreamReportLike | None = None
    ) -> None:
        self.joints = _names(joints)
        self.timeout = _real(timeout)
        self.report = report
        super().__init__(
            f"no report from joint(s) {', '.join(self.joints) or _shown(joints)} within "
            f"{_shown(timeout, 'g')} s; check their power, wiring and bus termination"
        )


class JointFault(CukekinError):
    """A joint controller reported a fault; streaming was stopped.

    Attributes:
        joint: Name of the joint.
        code: Its fault code (0 none, 1 drive, 2 encoder, 3 set-point timeout).
        report: The streaming report up to the stop, if streaming.
    """

    def __init__(self, joint: str, code: int, report: StreamReportLike | None = None) -> None:
        self.joint = _text(joint)
        self.code = _count(code)
        self.report = report
        super().__init__(
            f"joint {self.joint!r} reported fault code {_shown(code)}; streaming stopped"
        )


class BusError(CukekinError):
    """The CAN bus failed; streaming stopped at a frame boundary.

    Attributes:
        reason: What the bus said.
        report: The streaming report up to the failure (frames sent, timing).
    """

    def __init__(self, reason: str, report: StreamReportLike | None = None) -> None:
        self.reason = _text(reason)
        self.report = report
        try:
            sent = getattr(report, "frames_sent", None)
        except Exception:
            sent = None
        counted = isinstance(sent, (int, np.integer)) and not isinstance(sent, bool)
        after = f" after {sent} complete set-point frames" if counted else ""
        super().__init__(f"CAN bus error{after}: {self.reason}")
