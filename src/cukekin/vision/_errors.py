"""The vision side's own exceptions, refinements of cukekin's errors.

Like ``cukekin.canbus``'s, the two bad-argument refinements (:class:`BehindCameraError`,
:class:`DegenerateMotionError`, both :class:`~cukekin.InvalidArgumentError`, so
``ValueError``) live in ``cukekin.vision`` only; :class:`SingularInteractionError`
(a state of the arm, not a bad value) is in the flat namespace too.
"""

from __future__ import annotations

from .._errors import CukekinError, InvalidArgumentError, _count, _real, _text

__all__ = ["BehindCameraError", "DegenerateMotionError", "SingularInteractionError"]


class BehindCameraError(InvalidArgumentError):
    """A point to project lies behind the camera (or on its focal plane).

    Attributes:
        argument: The argument that held the point.
        index: Index of the first such point in the batch (a tuple; ``()`` for one point).
        depth: Its depth along the optical axis [m] (<= the camera's ``min_depth``).
    """

    def __init__(self, argument: str, index: tuple[int, ...], depth: float, minimum: float) -> None:
        try:
            self.index = tuple(_count(i) for i in index)
        except TypeError:  # constructors never raise (cukekin._errors' policy)
            self.index = ()
        self.depth = _real(depth)
        where = f" at index {self.index}" if self.index else ""
        super().__init__(
            argument,
            f"points in front of the camera (depth > {_real(minimum):g} m); filter them "
            "with in_view() first",
            f"depth {self.depth:g} m{where}",
        )


class DegenerateMotionError(InvalidArgumentError):
    """Hand-eye data that cannot determine the transform (too few or degenerate motions).

    Attributes:
        argument: The argument whose motions are degenerate.
        reason: Why, in words.
    """

    def __init__(self, argument: str, reason: str) -> None:
        self.reason = _text(reason)
        super().__init__(
            argument,
            "at least 3 poses whose relative motions rotate about at least two "
            "non-parallel axes (turn the wrist about different axes between poses)",
            self.reason,
        )


class SingularInteractionError(CukekinError):
    """The servo's feature Jacobian is singular: the arm cannot move the features there.

    Attributes:
        sigma_min: Its smallest singular value.
        threshold: The value below which it counts as singular.
    """

    def __init__(self, sigma_min: float, threshold: float) -> None:
        self.sigma_min = _real(sigma_min)
        self.threshold = _real(threshold)
        super().__init__(
            f"the interaction matrix times the arm's Jacobian is singular (smallest singular "
            f"value {self.sigma_min:.3g} < {self.threshold:.3g}): the arm cannot move the "
            "fruit's image in every direction here; move away from the singular "
            "configuration (arm stretched, fruit on the waist axis) or use damping"
        )
