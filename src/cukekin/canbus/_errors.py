"""The CAN side's own exceptions, refinements of cukekin's errors."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from .._errors import BusError, JointLimitError

if TYPE_CHECKING:
    from ._report import StreamReport

__all__ = ["DuplicateNode", "SetpointLimitError"]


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
        self.sample = sample
        self.args = (f"{self.args[0]} at set-point {sample}; nothing was sent",)


class DuplicateNode(BusError):
    """Two or more bus nodes answer as the same joint: check the nodes' identifiers.

    Attributes:
        joints: The joints answered for by more than one node.
        report: The streaming report up to the stop, if it happened mid-stream.
    """

    def __init__(self, joints: Sequence[str], report: StreamReport | None = None) -> None:
        self.joints = tuple(joints)
        super().__init__(
            f"more than one node answers as joint(s) {', '.join(self.joints)}; "
            "give each joint controller its own identifier",
            report,
        )
