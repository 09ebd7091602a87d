"""The exceptions cukekin raises.

Policy:

* Every error cukekin raises on purpose is a :class:`CukekinError`, which is a
  :class:`ValueError`, so ``except ValueError`` keeps working for callers that
  do not know this library.
* Each subclass carries its data as attributes (the argument, the joint, the
  limits, the residual) and its message names the argument and what was
  expected, or lists the valid choices.
* Exceptions of dependencies (Pinocchio's Boost.Python errors, numpy's
  conversion errors, python-can's bus errors) are caught at the boundary where
  cukekin calls them and re-raised as one of these, chained with ``from`` so the
  original stays visible in a traceback.
* Batch entry points never raise for a bad row: that row gets a status code.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

__all__ = [
    "BusError",
    "CukekinError",
    "FrameEncodeError",
    "JointFault",
    "JointsSilent",
    "MissingDependency",
    "FrameNotFound",
    "IKNotConverged",
    "InvalidArgumentError",
    "JointLimitError",
    "NonFiniteError",
    "ShapeError",
    "UnreachableTarget",
]


class StreamProgress(Protocol):
    """What a CAN error's ``report`` tells (``cukekin.canbus.StreamReport`` is one)."""

    @property
    def frames_planned(self) -> int:
        """Set-points to send."""

    @property
    def frames_sent(self) -> int:
        """Set-points sent."""

    @property
    def completed(self) -> bool:
        """Whether the stream ran to its last set-point."""


class CukekinError(ValueError):
    """Root of every error cukekin raises."""


class InvalidArgumentError(CukekinError):
    """An argument is not what the function expects.

    Attributes:
        argument: Name of the offending argument.
        expected: What was expected, in words.
        got: What was received, in words.
    """

    def __init__(self, argument: str, expected: str, got: str) -> None:
        self.argument = argument
        self.expected = expected
        self.got = got
        super().__init__(f"{argument}: expected {expected}, got {got}")


class ShapeError(InvalidArgumentError):
    """An array argument has the wrong shape."""


class NonFiniteError(InvalidArgumentError):
    """An argument holds NaN or an infinity where finite numbers are needed."""


class JointLimitError(CukekinError):
    """A joint value lies outside the joint's limits.

    Attributes:
        joint: Name of the joint.
        value: The offending value [rad].
        lower: Lower limit [rad].
        upper: Upper limit [rad].
    """

    def __init__(self, joint: str, value: float, lower: float, upper: float) -> None:
        self.joint = joint
        self.value = value
        self.lower = lower
        self.upper = upper
        super().__init__(
            f"joint {joint!r}: {value!r} rad is outside its limits [{lower!r}, {upper!r}] rad"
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
        target: Sequence[float],
        reason: str,
        joint: str | None = None,
        limit: tuple[float, float] | None = None,
    ) -> None:
        self.target = tuple(float(v) for v in target)
        self.reason = reason
        self.joint = joint
        self.limit = limit
        super().__init__(f"target {self.target} m is unreachable: {reason}")


class IKNotConverged(CukekinError):
    """The numerical IK stopped before reaching its tolerance.

    Attributes:
        residual: Norm of the final task error ([m], or mixed [m]/[rad] for
            SE3 targets).
        iterations: Iterations run, over all restarts.
    """

    def __init__(self, residual: float, iterations: int) -> None:
        self.residual = residual
        self.iterations = iterations
        super().__init__(
            f"numerical IK did not converge: residual {residual:.3e} after "
            f"{iterations} iterations; raise max_iterations or restarts, or "
            "check that the target is reachable"
        )


class FrameNotFound(CukekinError):
    """A frame name is not in the model.

    Attributes:
        frame: The name asked for.
        available: The frames the model has.
    """

    def __init__(self, frame: str, available: Sequence[str]) -> None:
        self.frame = frame
        self.available = tuple(available)
        super().__init__(
            f"frame {frame!r} not in the model; available frames: " + ", ".join(self.available)
        )


class MissingDependency(CukekinError):
    """An optional dependency is not installed.

    Attributes:
        package: The missing distribution.
        extra: The cukekin extra that brings it.
    """

    def __init__(self, package: str, extra: str) -> None:
        self.package = package
        self.extra = extra
        super().__init__(
            f"{package} is needed for this; install it with `pip install cukekin[{extra}]`"
        )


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
        self.signal = signal
        self.value = value
        self.minimum = minimum
        self.maximum = maximum
        self.sample = sample
        where = "" if sample is None else f" at sample {sample}"
        super().__init__(
            f"signal {signal!r}{where}: {value!r} is outside the encodable range "
            f"[{minimum!r}, {maximum!r}] (or not finite); nothing was sent"
        )


class JointsSilent(CukekinError):
    """Joint controllers did not answer in time.

    Attributes:
        joints: Names of the joints that stayed silent.
        timeout: How long was waited [s].
        report: The streaming report up to the stop, if it happened mid-stream.
    """

    def __init__(
        self, joints: Sequence[str], timeout: float, report: StreamProgress | None = None
    ) -> None:
        self.joints = tuple(joints)
        self.timeout = timeout
        self.report = report
        super().__init__(
            f"no report from joint(s) {', '.join(self.joints)} within {timeout:g} s; "
            "check their power, wiring and bus termination"
        )


class JointFault(CukekinError):
    """A joint controller reported a fault; streaming was stopped.

    Attributes:
        joint: Name of the joint.
        code: Its fault code (0 none, 1 drive, 2 encoder, 3 set-point timeout).
        report: The streaming report up to the stop, if streaming.
    """

    def __init__(self, joint: str, code: int, report: StreamProgress | None = None) -> None:
        self.joint = joint
        self.code = code
        self.report = report
        super().__init__(f"joint {joint!r} reported fault code {code}; streaming stopped")


class BusError(CukekinError):
    """The CAN bus failed; streaming stopped at a frame boundary.

    Attributes:
        reason: What the bus said.
        report: The streaming report up to the failure (frames sent, timing).
    """

    def __init__(self, reason: str, report: StreamProgress | None = None) -> None:
        self.reason = reason
        self.report = report
        sent = getattr(report, "frames_sent", None)
        after = "" if sent is None else f" after {sent} complete set-point frames"
        super().__init__(f"CAN bus error{after}: {reason}")
