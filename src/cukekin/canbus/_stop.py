"""Why a stream stopped, as a typed value (as ruckig returns a ``Result``)."""

from __future__ import annotations

import enum
from dataclasses import dataclass

from .._errors import InvalidArgumentError
from .._validate import as_int, describe
from ._protocol import JOINTS

__all__ = ["StopKind", "StopReason"]


class StopKind(enum.Enum):
    """What ended a stream before its last set-point."""

    STOPPED = "stopped"
    """``stop()`` was called (the streamer's or the monitor's)."""
    FAULT = "fault"
    """A joint controller reported a fault."""
    SILENT = "silent"
    """Joints fell silent for longer than the watchdog."""
    DUPLICATE = "duplicate"
    """Two or more nodes answer as the same joint."""
    BUS_ERROR = "bus error"
    """The bus driver failed to send."""


@dataclass(frozen=True)
class StopReason:
    """Why a stream stopped.

    Attributes:
        kind: What happened.
        joints: The joints concerned (the faulted, silent or duplicated
            ones), in frame order; empty for a stop or a bus error.
        code: The fault code of a :attr:`StopKind.FAULT`, else None.
        detail: What the bus driver said, for a :attr:`StopKind.BUS_ERROR`.
    """

    kind: StopKind
    joints: tuple[str, ...] = ()
    code: int | None = None
    detail: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.kind, StopKind):
            choices = ", ".join(f"StopKind.{k.name}" for k in StopKind)
            raise InvalidArgumentError("kind", f"one of {choices}", describe(self.kind))
        if not isinstance(self.joints, tuple) or not all(j in JOINTS for j in self.joints):
            raise InvalidArgumentError(
                "joints", f"a tuple of joint names from {JOINTS}", describe(self.joints)
            )
        if self.code is not None:
            object.__setattr__(self, "code", as_int(self.code, "code", minimum=0, maximum=255))
        if (self.code is None) == (self.kind is StopKind.FAULT):
            raise InvalidArgumentError(
                "code", "a fault code for StopKind.FAULT and None otherwise", repr(self.code)
            )
        if not isinstance(self.detail, str):
            raise InvalidArgumentError("detail", "a str", describe(self.detail))

    def __str__(self) -> str:
        text = self.kind.value
        if self.joints:
            text += ": " + ", ".join(self.joints)
        if self.code is not None:
            text += f" code {self.code}"
        if self.detail:
            text += f": {self.detail}"
        return text
