"""The command line's unit system, number formats and failures.

Operators' units (mm, deg) unless ``--si`` (m, rad). Numbers go out in the
active units: two decimals in operators' units (as the paper prints angles and
millimetres), six significant digits in SI, and never ``-0``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable
from dataclasses import dataclass

__all__ = ["CliError", "Units", "decimal", "number"]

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


@dataclass(frozen=True)
class Units:
    """The active unit system of one command line call.

    Attributes:
        si: True for m and rad, False for mm and deg.
    """

    si: bool = False

    @property
    def length(self) -> str:
        """Name of the length unit."""
        return "m" if self.si else "mm"

    @property
    def angle(self) -> str:
        """Name of the angle unit."""
        return "rad" if self.si else "deg"

    @property
    def metre(self) -> float:
        """Length units per metre."""
        return 1.0 if self.si else 1e3

    @property
    def radian(self) -> float:
        """Angle units per radian."""
        return 1.0 if self.si else 180.0 / math.pi

    def fmt(self, value: float) -> str:
        """One output number: two decimals (mm, deg) or 6 significant digits (SI)."""
        if not math.isfinite(value):
            return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        if self.si:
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
