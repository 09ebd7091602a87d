"""Measurements as CSV, in degrees and millimetres, as an instrument exports them.

The CSV has one header row of ``n`` joint names then ``x, y, z``, then one row
per measurement; blank lines and lines starting with ``#`` are skipped. A column
may state its unit, and a stated unit is the one read: in brackets or
parentheses after any name (``x [mm]``, ``x (m)``, ``waist [deg]``,
``waist [rad]``), or after ``_`` for x, y, z (``x_mm``). The file is read
through the one capped reader (:func:`cukekin._validate.read_bytes_capped`): at
most :data:`MAX_MEASUREMENT_BYTES`, and never a FIFO.
"""

from __future__ import annotations

import csv
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import (
    as_float_array,
    describe,
    frozen_copy,
    read_text_capped,
    write_text_atomic,
)

__all__ = [
    "MAX_MEASUREMENT_BYTES",
    "Measurements",
    "as_path",
    "read_measurements",
    "write_measurements",
]

AngleUnit = Literal["deg", "rad"]
LengthUnit = Literal["mm", "m"]
_ANGLE = {"deg": math.pi / 180.0, "rad": 1.0}
_LENGTH = {"mm": 1e-3, "m": 1.0}

MAX_MEASUREMENT_BYTES = 64 * 1024 * 1024
"""The largest measurements CSV read [bytes] (about a million rows); a larger
file, or an endless device such as ``/dev/zero``, is refused after reading this much."""

_ALIASES = {
    "millimetre": "mm",
    "millimetres": "mm",
    "millimeter": "mm",
    "millimeters": "mm",
    "metre": "m",
    "metres": "m",
    "meter": "m",
    "meters": "m",
    "degree": "deg",
    "degrees": "deg",
    "radian": "rad",
    "radians": "rad",
}


@dataclass(frozen=True, eq=False)
class Measurements:
    """Measured configurations and tool positions, in SI units.

    Attributes:
        q: Joint angles as the encoders read them [rad], ``(N, n)``.
        positions: Tool positions in the instrument frame [m], ``(N, 3)``; NaN
            in the rows of failed readings.
        joint_names: The joint columns' names, ``n`` of them.

    Raises:
        ShapeError: the shapes do not agree.
        NonFiniteError: NaN or infinite joint angles.
        InvalidArgumentError: not numbers, or names a CSV header cannot hold.
    """

    q: FloatArray
    positions: FloatArray
    joint_names: tuple[str, ...]

    def __post_init__(self) -> None:
        q = frozen_copy(as_float_array(self.q, "q"))
        if q.ndim != 2 or q.shape[1] == 0:
            raise ShapeError("q", "shape (N, n) with n >= 1", f"shape {q.shape}")
        if q.shape[0] == 0:
            raise ShapeError("q", f"shape (N, {q.shape[1]}) with N >= 1", f"shape {q.shape}")
        positions = frozen_copy(as_float_array(self.positions, "positions", finite=False))
        if positions.shape != (q.shape[0], 3):
            raise ShapeError("positions", f"shape ({q.shape[0]}, 3)", f"shape {positions.shape}")
        names = _names(self.joint_names, q.shape[1])
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "joint_names", names)


def as_path(value: object, name: str = "path") -> Path:
    """``value`` as a :class:`Path` if it is a str or an ``os.PathLike`` of one, else raise."""
    if isinstance(value, str) and value:
        return Path(value)
    if isinstance(value, os.PathLike):
        text = os.fspath(value)
        if isinstance(text, str) and text:
            return Path(text)
    raise InvalidArgumentError(
        name, "a file path (a non-empty str or os.PathLike)", describe(value)
    )


def _names(value: object, count: int) -> tuple[str, ...]:
    """``count`` joint names that a CSV header can hold (no commas, quotes or line breaks)."""
    expected = f"{count} names, each a non-empty str without ',', '\"' or line breaks"
    if isinstance(value, (str, bytes)) or not isinstance(value, (tuple, list)):
        raise InvalidArgumentError("joint_names", expected, describe(value))
    names = tuple(value)
    bad = [n for n in names if not isinstance(n, str) or not n.strip() or re.search(r'[,"\r\n]', n)]
    if len(names) != count or bad:
        raise InvalidArgumentError("joint_names", expected, describe(value))
    return tuple(str(n) for n in names)


def _unit(value: object, name: str, table: dict[str, float]) -> float:
    if not isinstance(value, str) or value not in table:
        raise InvalidArgumentError(name, f"one of {sorted(table)}", describe(value))
    return table[value]


def _split_unit(cell: str, suffix: bool) -> tuple[str, str | None]:
    """``'x [mm]'`` -> ``('x', 'mm')``; with ``suffix``, ``'X_mm'`` -> ``('X', 'mm')``."""
    text = cell.strip()
    for opening, closing in (("[", "]"), ("(", ")")):  # linear: no regex backtracking
        start = text.rfind(opening)
        if text.endswith(closing) and start > 0 and text[:start].strip():
            return text[:start].rstrip(), text[start + 1 : -1].strip().lower()
    if suffix:
        parts = re.split(r"[\s_]+", text, maxsplit=1)
        if len(parts) == 2 and parts[1]:
            return parts[0], parts[1].strip().lower()
    return text, None


def _column(cell: str) -> str:
    """``'x [mm]'``, ``'X_mm'`` -> ``'x'``."""
    return _split_unit(cell, suffix=True)[0].strip().lower()


def _header(cells: list[str], number: int) -> list[str]:
    header = [cell.strip() for cell in cells]
    if len(header) < 4 or [_column(c) for c in header[-3:]] != ["x", "y", "z"]:
        line = ",".join(cells)
        hint = " (comma-separated)" if len(cells) == 1 and re.search(r"[;\t|]", line) else ""
        raise InvalidArgumentError(
            "path",
            f"a header of joint names then x, y, z{hint} (e.g. waist,shoulder,elbow,wrist,x,y,z)",
            f"line {number}: {line!r}",
        )
    if not all(_split_unit(c, suffix=False)[0] for c in header[:-3]):
        raise InvalidArgumentError(
            "path", "a name for every joint column", f"line {number}: {','.join(cells)!r}"
        )
    return header


def _scales(
    header: list[str], angle_unit: str | None, length_unit: str | None
) -> tuple[tuple[str, ...], list[float]]:
    """The joint names and each column's factor to SI.

    A unit the header states is the one read (the file says what it holds); the
    arguments give the unit of the columns that state none.
    """
    names: list[str] = []
    factors: list[float] = []
    joints = len(header) - 3
    for k, cell in enumerate(header):
        is_joint = k < joints
        name, stated = _split_unit(cell, suffix=not is_joint)
        stated = _ALIASES.get(stated, stated) if stated is not None else None
        table, given = (_ANGLE, angle_unit) if is_joint else (_LENGTH, length_unit)
        kind = "angle" if is_joint else "length"
        if stated is not None and stated not in table:
            raise InvalidArgumentError(
                "path",
                f"a {kind} unit of {sorted(table)} in the header's column {cell!r}",
                repr(stated),
            )
        unit = stated or given or ("deg" if is_joint else "mm")
        factors.append(table[unit])
        if is_joint:
            names.append(name)
    return tuple(names), factors


def _row(cells: list[str], joints: int, number: int) -> list[float]:
    """One measurement's numbers; an empty or ``nan`` position cell is a failed reading."""
    try:
        values = [float(c) if c.strip() else math.nan for c in cells]
    except ValueError:
        raise InvalidArgumentError(
            "path", "numbers in every cell", f"line {number}: {','.join(cells)!r}"
        ) from None
    angles, point = values[:joints], values[joints:]
    if not all(math.isfinite(v) for v in angles) or any(math.isinf(v) for v in point):
        raise InvalidArgumentError(
            "path",
            "finite joint angles, and finite positions or empty cells for a failed reading",
            f"line {number}: {','.join(cells)!r}",
        )
    return values


def _parse(text: str) -> tuple[list[str] | None, list[list[float]]]:
    header: list[str] | None = None
    rows: list[list[float]] = []
    for number, cells in enumerate(csv.reader(text.splitlines()), start=1):
        if not cells or not "".join(cells).strip() or cells[0].lstrip().startswith("#"):
            continue
        if header is None:
            header = _header(cells, number)
            continue
        if len(cells) != len(header):
            raise InvalidArgumentError(
                "path",
                f"{len(header)} cells per row like the header",
                f"line {number}: {len(cells)}",
            )
        rows.append(_row(cells, len(header) - 3, number))
    return header, rows


def read_measurements(
    path: str | os.PathLike[str],
    *,
    angle_unit: AngleUnit | None = None,
    length_unit: LengthUnit | None = None,
) -> Measurements:
    """Read measurements from a CSV file (joint angles, then x, y, z).

    A unit the header states for a column (``x [m]``, ``x_mm``, ``waist [rad]``;
    also spelt out: ``[metres]``, ``[degrees]``) is the unit that column is read
    in, whatever the arguments say; the columns that state none are in
    ``angle_unit`` and ``length_unit``.

    Args:
        path: The CSV file (not a FIFO; at most :data:`MAX_MEASUREMENT_BYTES`).
        angle_unit: Unit of the joint columns whose header states none,
            ``"deg"`` or ``"rad"``; None: degrees.
        length_unit: Unit of the x, y, z columns whose header states none,
            ``"mm"`` or ``"m"``; None: millimetres.

    Returns:
        The :class:`Measurements`, in rad and m. Empty cells read as NaN (a
        failed reading; :func:`cukekin.calibrate` names its row).

    Raises:
        InvalidArgumentError: the file cannot be read (or is a FIFO, socket or
            folder, larger than :data:`MAX_MEASUREMENT_BYTES`, or not UTF-8
            text); no header ending in x, y, z, or a joint column without a
            name; a header unit that is not one of those above; a row of the
            wrong length, with a cell that is not a number, a joint angle that
            is empty or not finite, or an infinite position (``inf``, ``1e400``;
            the message gives the line); a bad unit argument.
    """
    if angle_unit is not None:
        _unit(angle_unit, "angle_unit", _ANGLE)
    if length_unit is not None:
        _unit(length_unit, "length_unit", _LENGTH)
    target = as_path(path)
    text = read_text_capped(
        target,
        "path",
        "a readable CSV file",
        cap=MAX_MEASUREMENT_BYTES,
        cap_name="MAX_MEASUREMENT_BYTES",
    ).removeprefix("\ufeff")  # a spreadsheet's byte-order mark
    try:
        header, rows = _parse(text)
    except csv.Error as error:  # a field beyond csv's limit, a NUL byte
        raise InvalidArgumentError("path", "a CSV file", f"{path!s} ({error})") from None
    if header is None:
        raise InvalidArgumentError("path", "a CSV file with a header row", "no rows")
    names, factors = _scales(header, angle_unit, length_unit)
    data = np.array(rows, dtype=np.float64).reshape(len(rows), len(header)) * factors
    return Measurements(data[:, :-3], data[:, -3:], names)


def write_measurements(
    path: str | os.PathLike[str],
    q: ArrayLike,
    positions: ArrayLike,
    joint_names: tuple[str, ...],
    *,
    comment: str = "",
) -> None:
    """Write measurements as CSV in degrees and millimetres (what :func:`read_measurements` reads).

    Args:
        path: File to write.
        q: Joint angles [rad], ``(N, n)``.
        positions: Tool positions [m], ``(N, 3)``.
        joint_names: The ``n`` joint names of the header.
        comment: Lines to put first, each as a ``#`` comment.

    Raises:
        ShapeError: the shapes do not agree.
        NonFiniteError: NaN or infinite values.
        InvalidArgumentError: the file cannot be written, or bad names.
    """
    data = Measurements(as_float_array(q, "q"), as_float_array(positions, "positions"), joint_names)
    if not isinstance(comment, str):
        raise InvalidArgumentError("comment", "a str", describe(comment))
    target = as_path(path)
    lines = [f"# {line}" for line in comment.splitlines()]
    lines.append(",".join([*data.joint_names, "x [mm]", "y [mm]", "z [mm]"]))
    with np.errstate(over="ignore"):
        degrees, millimetres = np.degrees(data.q), data.positions * 1e3
    for name, values, unit in (("q", degrees, "deg"), ("positions", millimetres, "mm")):
        if not np.isfinite(values).all():
            raise InvalidArgumentError(
                name, f"values finite in {unit}", "values beyond float64's range"
            )
    for angles, point in zip(degrees, millimetres, strict=True):
        lines.append(
            ",".join(f"{v:.4f}" for v in angles) + "," + ",".join(f"{v:.4f}" for v in point)
        )
    write_text_atomic(target, "\n".join(lines) + "\n", "path", "a writable file")
