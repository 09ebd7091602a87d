"""A row's fruit from a CSV file: positions, obstacle names, approach directions."""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import FloatArray
from .._validate import describe, read_text_capped
from ._fields import floats

__all__ = ["MAX_FRUIT_BYTES", "FruitFile", "read_fruit"]

MAX_FRUIT_BYTES = 16 * 1024 * 1024
"""The largest fruit file :func:`read_fruit` reads [bytes]."""
_COLUMNS = ("x", "y", "z", "name", "dx", "dy", "dz")
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)
_SCALE = {"m": 1.0, "mm": 1e-3}


@dataclass(frozen=True, eq=False)
class FruitFile:
    """What :func:`read_fruit` read.

    Attributes:
        positions: Fruit positions [m], shape ``(N, 3)``.
        names: Each fruit's obstacle name ("" where the file has none).
        directions: Approach directions, shape ``(N, 3)``, or None (no dx, dy, dz columns).
    """

    positions: FloatArray
    names: tuple[str, ...]
    directions: FloatArray | None = None

    def __post_init__(self) -> None:
        n = floats(self, "positions", (None, 3)).shape[0]
        if not isinstance(self.names, tuple) or len(self.names) != n:
            raise InvalidArgumentError("names", f"a tuple of {n} str", describe(self.names))
        if not all(isinstance(name, str) for name in self.names):
            raise InvalidArgumentError("names", "str", describe(self.names))
        if self.directions is not None:
            floats(self, "directions", (n, 3))


def read_fruit(path: str | os.PathLike[str], *, unit: Literal["mm", "m"] = "mm") -> FruitFile:
    """Read a row's fruit from a CSV file.

    A header names the columns: ``x``, ``y``, ``z`` (required), ``name`` (the
    fruit's obstacle in the scene) and ``dx``, ``dy``, ``dz`` (an approach
    direction, unitless), in any order, separated by commas. A bracketed unit in
    the header (``x [m]``) is honoured; else lengths are in ``unit``. ``#``
    starts a comment; blank lines are skipped. At most :data:`MAX_FRUIT_BYTES`.

    Args:
        path: The file.
        unit: The lengths' unit where the header gives none: ``"mm"`` or ``"m"``.

    Returns:
        A :class:`FruitFile` (positions in metres).

    Raises:
        InvalidArgumentError: an unreadable file, a bad header, a bad line (the
            message names the line), or no fruit at all (an empty row).
    """
    if not isinstance(unit, str) or unit not in _SCALE:
        raise InvalidArgumentError("unit", "'mm' or 'm'", repr(unit))
    text = read_text_capped(
        path, "path", "a readable fruit CSV file", cap=MAX_FRUIT_BYTES, cap_name="MAX_FRUIT_BYTES"
    )
    text = text.removeprefix("\ufeff")  # a spreadsheet's byte-order mark
    shown = os.fspath(path)
    header: list[str] | None = None
    scale: dict[str, float] = {}
    points: list[list[float]] = []
    names: list[str] = []
    dirs: list[list[float]] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        fields = [f.strip() for f in line.split(",")]
        where = f"{shown!r} line {number}"
        if header is None:
            header = []
            for field in fields:
                match = re.fullmatch(r"([a-z]+)\s*(?:\[\s*(mm|m)\s*\])?", field.lower())
                if match is None or match.group(1) not in _COLUMNS:
                    raise InvalidArgumentError(
                        "path",
                        f"a header of columns among {', '.join(_COLUMNS)}",
                        f"{where}: {line!r}",
                    )
                header.append(match.group(1))
                scale[match.group(1)] = _SCALE[match.group(2) or unit]
            if not {"x", "y", "z"} <= set(header) or len(set(header)) != len(header):
                raise InvalidArgumentError(
                    "path", "x, y and z in the header, each once", f"{where}: {line!r}"
                )
            has = {"dx", "dy", "dz"} & set(header)
            if has and has != {"dx", "dy", "dz"}:
                raise InvalidArgumentError("path", "dx, dy and dz together", f"{where}: {line!r}")
            continue
        if len(fields) != len(header):
            raise InvalidArgumentError(
                "path", f"{len(header)} fields a line", f"{where}: {len(fields)}"
            )
        row = dict(zip(header, fields, strict=True))
        keys = [k for k in header if k != "name"]
        if not all(_NUMBER.fullmatch(row[k]) for k in keys):
            raise InvalidArgumentError("path", "ASCII decimal numbers", f"{where}: {line!r}")
        values = {k: float(row[k]) for k in keys}
        if not all(math.isfinite(v) for v in values.values()):
            raise InvalidArgumentError("path", "finite numbers", f"{where}: {line!r}")
        points.append([values[k] * scale[k] for k in ("x", "y", "z")])
        names.append(row.get("name", ""))
        if "dx" in values:
            dirs.append([values["dx"], values["dy"], values["dz"]])
    if not points:
        raise InvalidArgumentError(
            "path", "a CSV file with at least one fruit", f"{shown!r}: none (an empty row)"
        )
    return FruitFile(np.array(points), tuple(names), np.array(dirs) if dirs else None)
