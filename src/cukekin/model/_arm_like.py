"""What the helpers of :class:`cukekin.Arm` read of it, as a protocol.

The modules that give ``Arm`` a method (``_velocity``, ``_yourdfpy``,
``_pinocchio``'s ``fk_se3``, ``_summary``) type their ``arm`` argument with
this protocol rather than importing ``Arm``: ``_arm`` imports them, so an
import back would be a circle (tests/test_layering.py looks for circles).
"""

from __future__ import annotations

from typing import Any, Protocol

from .._typing import FloatArray

__all__ = ["ArmLike"]


class ArmLike(Protocol):
    """The part of :class:`cukekin.Arm` its helper modules use."""

    @property
    def n(self) -> int:
        """Configuration size ``nq``."""

    @property
    def model(self) -> Any:
        """The ``pinocchio.Model``."""

    @property
    def urdf(self) -> str:
        """The URDF text."""

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Moving joints' names."""

    @property
    def lower(self) -> FloatArray:
        """Lower position limits, ``(n,)``."""

    @property
    def upper(self) -> FloatArray:
        """Upper position limits, ``(n,)``."""

    @property
    def velocity_limit(self) -> FloatArray:
        """Velocity limits, ``(nv,)``."""

    @property
    def acceleration_limit(self) -> FloatArray:
        """Acceleration limits, ``(nv,)``."""

    def check_q(self, q: Any, name: str = "q") -> FloatArray:
        """Validated joint values."""

    def fk(self, q: Any) -> FloatArray:
        """Tool-to-base transforms."""

    def jacobian(self, q: Any) -> FloatArray:
        """Tool Jacobians in base axes."""
