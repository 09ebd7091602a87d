"""The command line's unit system, number formats and failures.

Operators' units (mm, deg) unless ``--si`` (m, rad); ``--length-unit`` and
``--angle-unit`` set one of the two on its own (degrees with metres, say), and
win over ``--si``. Numbers go out in the active units: two decimals in
operators' units (as the paper prints angles and millimetres), six significant
digits when either unit is SI, and never ``-0``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

__all__ = ["ANGLE_UNITS", "LENGTH_UNITS", "CliError", "Units", "decimal", "number"]

LENGTH_UNITS = ("mm", "m")
"""The choices of ``--length-unit``."""
ANGLE_UNITS = ("deg", "rad")
"""The choices of ``--angle-unit``."""

_DECIMAL = re.compile(
    r"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)",
    re.ASCII | re.IGNORECASE,
)


class CliError(Exception):
    """A failure the command line reports in one line (and in JSON under ``--json``).

    Attributes:
        message: What went wrong, in the user's units.
        code: The exit code: 2 for bad input, 1 for a valid question whose
            answer is no.
        status: A short machine-readable word for ``--json`` output.
    """

    def __init__(self, message: str, code: int = 2, status: str = "INVALID_ARGUMENT") -> None:
        super().__init__(message)
        self.message = message
        self.code = code
        self.status = status


def decimal(text: str) -> float:
    """An ASCII decimal number (``-1.5``, ``2e3``, ``inf``), as Python's ``float`` reads it.

    ``float`` alone also takes ``5_00``, Arabic-Indic and other Unicode digits
    and surrounding Unicode spaces; an operator's file or command line holding
    those is more likely a mistake than a number.

    Raises:
        ValueError: ``text`` is anything else.
    """
    if _DECIMAL.fullmatch(text) is None:
        raise ValueError(f"not an ASCII decimal number: {text!r}")
    return float(text)


def number(value: float, digits: int = 6) -> str:
    """``value`` with ``digits`` significant digits, no float noise, no ``-0``."""
    text = f"{float(value):.{digits}g}"
    return "0" if text in ("-0", "0") else text


def _option(argv: Sequence[str], option: str, choices: tuple[str, ...]) -> str | None:
    """The last valid value of ``option`` in ``argv`` (``--opt V`` or ``--opt=V``), or None."""
    found = None
    for k, arg in enumerate(argv):
        value = None
        if arg == option and k + 1 < len(argv):
            value = argv[k + 1]
        elif arg.startswith(option + "="):
            value = arg[len(option) + 1 :]
        if value in choices:
            found = value
    return found


@dataclass(frozen=True)
class Units:
    """The active unit system of one command line call.

    Attributes:
        si: True for m and rad, False for mm and deg (each unless set below).
        length_unit: ``"mm"`` or ``"m"`` whatever ``si`` says, or None.
        angle_unit: ``"deg"`` or ``"rad"`` whatever ``si`` says, or None.
    """

    si: bool = False
    length_unit: Literal["mm", "m"] | None = None
    angle_unit: Literal["deg", "rad"] | None = None

    @classmethod
    def from_argv(cls, argv: Sequence[str]) -> Units:
        """The units a command line asks for (read before parsing: the help is in them)."""
        length = _option(argv, "--length-unit", LENGTH_UNITS)
        angle = _option(argv, "--angle-unit", ANGLE_UNITS)
        return cls(
            si="--si" in argv,
            length_unit="m" if length == "m" else "mm" if length == "mm" else None,
            angle_unit="rad" if angle == "rad" else "deg" if angle == "deg" else None,
        )

    @property
    def length(self) -> Literal["mm", "m"]:
        """Name of the length unit."""
        if self.length_unit is not None:
            return self.length_unit
        return "m" if self.si else "mm"

    @property
    def angle(self) -> Literal["deg", "rad"]:
        """Name of the angle unit."""
        if self.angle_unit is not None:
            return self.angle_unit
        return "rad" if self.si else "deg"

    @property
    def operators(self) -> bool:
        """True when both units are the operators' (mm and deg): numbers get two decimals."""
        return self.length == "mm" and self.angle == "deg"

    @property
    def metre(self) -> float:
        """Length units per metre."""
        return 1.0 if self.length == "m" else 1e3

    @property
    def radian(self) -> float:
        """Angle units per radian."""
        return 1.0 if self.angle == "rad" else 180.0 / math.pi

    def fmt(self, value: float) -> str:
        """One output number: two decimals (mm and deg) or 6 significant digits (else)."""
        if not math.isfinite(value):
            return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        if not self.operators:
            return number(value)
        text = f"{value:.2f}"
        return "0.00" if text == "-0.00" else text

    def row(self, values: Iterable[float]) -> str:
        """Numbers separated by spaces, each as :meth:`fmt`."""
        return " ".join(self.fmt(float(v)) for v in values)

    def lengths(self, values_m: Iterable[float]) -> str:
        """``(a, b, c) mm``: lengths given in metres, in the active unit, for messages."""
        return f"({', '.join(number(v * self.metre) for v in values_m)}) {self.length}"

    def length_text(self, value_m: float) -> str:
        """``148.4 mm``: one length given in metres, for messages."""
        return f"{number(value_m * self.metre)} {self.length}"

    def angle_text(self, value_rad: float) -> str:
        """``-90 deg``: one angle given in radians, for messages."""
        return f"{number(value_rad * self.radian)} {self.angle}"

    def speed_text(self, values_rad: Iterable[float], power: str = "") -> str:
        """``28.6479 deg/s`` for equal joint limits, ``(a, b, c, d) deg/s`` otherwise."""
        texts = [number(v * self.radian) for v in values_rad]
        shown = texts[0] if len(set(texts)) == 1 else f"({', '.join(texts)})"
        return f"{shown} {self.angle}/s{power}"
