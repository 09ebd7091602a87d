"""Tool targets from a CSV file (the vision system's log, a test plan)."""

from __future__ import annotations

import csv
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from .._errors import InvalidArgumentError
from .._typing import FloatArray
from .._validate import as_float_array, describe

__all__ = ["targets_from_csv"]

UNITS = {"mm": 1e-3, "m": 1.0}


def targets_from_csv(path: str | os.PathLike[str], units: str = "mm") -> Iterator[FloatArray]:
    """Targets from a CSV file with columns x, y, z.

    ``#`` lines and blank lines are skipped; a first row that is not numbers
    is a header. Every other row must start with three finite numbers.

    Args:
        path: The file.
        units: ``"mm"`` (default) or ``"m"``.

    Returns:
        An iterator of targets [m], ``(3,)`` each, read as it is consumed.

    Raises:
        InvalidArgumentError: ``path`` is not a readable file, ``units`` is not
            a choice, or (while reading) a row is not three finite numbers.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidArgumentError("path", "a path of a CSV file", describe(path))
    file = Path(path)
    if not file.is_file():
        raise InvalidArgumentError("path", "an existing CSV file", repr(str(file)))
    scale = UNITS.get(units) if isinstance(units, str) else None
    if scale is None:
        raise InvalidArgumentError("units", "'mm' or 'm'", describe(units))
    return _rows(file, scale)


def _rows(file: Path, scale: float) -> Iterator[FloatArray]:
    try:
        with file.open(newline="") as handle:
            first = True
            for line, row in enumerate(csv.reader(_lines(handle, file)), 1):
                if not row or not "".join(row).strip() or row[0].strip().startswith("#"):
                    continue
                values = _numbers(row)
                if values is None and first:
                    first = False
                    continue  # the header
                first = False
                if values is None:
                    raise InvalidArgumentError(
                        "path", f"numbers x, y, z on line {line} of {file}", repr(row)
                    )
                target: Any = as_float_array(values, f"target on line {line} of {file}", last=3)
                yield target * scale
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InvalidArgumentError("path", "a readable CSV file", f"{file}: {exc}") from exc


MAX_LINE_CHARS = 4096
"""A longer line of a targets file is refused (a huge or sparse file is never read whole)."""


def _lines(handle: Any, file: Path) -> Iterator[str]:
    """The lines of ``handle``, each read within :data:`MAX_LINE_CHARS` characters."""
    while line := handle.readline(MAX_LINE_CHARS + 1):
        if len(line) > MAX_LINE_CHARS:
            raise InvalidArgumentError(
                "path", f"a CSV file of lines of at most {MAX_LINE_CHARS} characters", str(file)
            )
        yield line


def _numbers(row: list[str]) -> list[float] | None:
    if len(row) < 3:
        return None
    try:
        return [float(v) for v in row[:3]]
    except ValueError:
        return None
