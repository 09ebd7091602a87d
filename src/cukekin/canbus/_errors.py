"""The CAN side's own exceptions, refinements of cukekin's errors."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from .._errors import BusError, InvalidArgumentError, JointLimitError, _count, _names, _real, _text

if TYPE_CHECKING:
    from ._report import StreamReport

__all__ = ["DuplicateNode", "SetpointLimitError", "SetpointStepError"]


class SetpointLimitError(JointLimitError):
    """A set-point lies outside its joint's limits; nothing was sent.

    Raised by the streamer before the first frame of a stream goes out.

    Attributes:
        joint: Name of the joint.
        value: The offending set-point [rad].
        lower: Lower limit [rad].
        upper: Upper limit [rad].
        sample: Index of the set-point in the stream.
    """

    def __init__(self, joint: str, value: float, lower: float, upper: float, sample: int) -> None:
        super().__init__(joint, value, lower, upper)
        self.sample = _count(sample)
        self.args = (f"{self.args[0]} at set-point {self.sample}; nothing was sent",)


class SetpointStepError(InvalidArgumentError):
    """Set-points step faster than the streamer's velocity or acceleration limit.

    Attributes:
        argument: ``q`` (nothing was sent) or ``replan`` (the stream stopped
            before the replan's row; ``report`` says what was sent).
        joint: Name of the joint.
        sample: Index of the row the offending step ends at (in ``q``, or in
            the replan's set-points).
        quantity: ``"velocity"`` or ``"acceleration"``.
        value: The step's rate [rad/s or rad/s^2].
        limit: The limit it exceeds [same unit].
        report: The streaming report for a refused replan, else None.
    """

    def __init__(
        self, argument: str, joint: str, sample: int, quantity: str, value: float, limit: float
    ) -> None:
        joint, quantity = _text(joint), _text(quantity)
        sample, value, limit = _count(sample), _real(value), _real(limit)
        unit = "rad/s" if quantity == "velocity" else "rad/s^2"
        super().__init__(
            argument,
            f"set-points whose {quantity} stays within {limit:.6g} {unit} for joint {joint} "
            "(plan the move with the streamer's vmax and amax, e.g. sampled_cycloidal "
            "with min_duration)",
            f"a step of {value:.6g} {unit} into set-point {sample}; nothing was sent",
        )
        self.joint, self.sample, self.quantity = joint, sample, quantity
        self.value, self.limit = value, limit
        self.report: StreamReport | None = None


class DuplicateNode(BusError):
    """Two or more bus nodes answer as the same joint: check the nodes' identifiers.

    Attributes:
        joints: The joints answered for by more than one node.
        report: The streaming report up to the stop, if it happened mid-stream.
    """

    def __init__(self, joints: Sequence[str], report: StreamReport | None = None) -> None:
        self.joints = _names(joints)
        super().__init__(
            f"more than one node answers as joint(s) {', '.join(self.joints)}; "
            "give each joint controller its own identifier",
            report,
        )
