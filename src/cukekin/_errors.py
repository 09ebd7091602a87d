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

__all__ = [
    "CukekinError",
    "FrameNotFound",
    "IKNotConverged",
    "InvalidArgumentError",
    "JointLimitError",
    "NonFiniteError",
    "ShapeError",
    "UnreachableTarget",
]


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
