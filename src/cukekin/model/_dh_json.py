"""A D-H table as a JSON file: the geometry an operator keeps beside the arm.

The file holds SI units (m, rad, rad/s, rad/s^2, N m), said once in its
``"units"`` field so that a file written in mm or degrees is refused rather than
read as metres::

    {"format": "cukekin-dh", "version": 1, "units": "SI",
     "convention": "standard",
     "links": [{"name": "waist", "a": 0.0, "alpha": 1.5707963267948966, "d": 0.27,
                "theta": 0.0, "lower": -1.5707963267948966, "upper": 1.5707963267948966,
                "velocity": 0.5, "effort": 10.0, "acceleration": 1.0}, ...],
     "base": [[1, 0, 0, 0], ...], "tool": [[1, 0, 0, 0], ...]}

``save_dh_table`` then ``load_dh_table`` gives back equal links and transforms (floats are
written with ``repr``, which reads back exactly). JSON only: YAML needs PyYAML,
which is not a dependency of cukekin.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from .._errors import InvalidArgumentError
from .._validate import describe, read_text_capped
from ._dh import DHLink, DHTable
from ._pinocchio import MAX_URDF_BYTES

__all__ = ["dh_table_from_dict", "dh_table_to_dict", "load_dh_table", "save_dh_table"]

_FORMAT = "cukekin-dh"
_VERSION = 1
_LINK_FIELDS = ("a", "alpha", "d", "theta", "lower", "upper", "velocity", "effort", "acceleration")
_REQUIRED_LINK_FIELDS = ("a", "alpha", "d")


def dh_table_to_dict(table: DHTable) -> dict[str, Any]:
    """The JSON-ready dictionary of a table (the module docstring shows its form).

    Args:
        table: The table.

    Returns:
        A dictionary of plain floats, strings and lists.

    Raises:
        InvalidArgumentError: ``table`` is not a DHTable.
    """
    if not isinstance(table, DHTable):
        raise InvalidArgumentError("table", "a DHTable", describe(table))
    links = [
        {"name": link.name, **{key: float(getattr(link, key)) for key in _LINK_FIELDS}}
        for link in table.links
    ]
    return {
        "format": _FORMAT,
        "version": _VERSION,
        "units": "SI",
        "convention": table.convention,
        "links": links,
        "base": table.transform_dh0_to_base.tolist(),
        "tool": table.transform_tool_to_dhn.tolist(),
    }


def _field(data: dict[str, Any], key: str, where: str) -> Any:
    if key not in data:
        raise InvalidArgumentError(where, f"a field {key!r}", f"fields {sorted(data)}")
    return data[key]


def dh_table_from_dict(data: Any) -> DHTable:
    """The table of a dictionary written by :func:`dh_table_to_dict`.

    Args:
        data: The dictionary.

    Returns:
        The table (validated as any :class:`DHTable`).

    Raises:
        InvalidArgumentError: a field is missing, unknown or of a bad value
            (the message names it: ``links[2].alpha``), or the units are not SI.
    """
    if not isinstance(data, dict):
        raise InvalidArgumentError("dh", "a JSON object", describe(data))
    if data.get("format") != _FORMAT or data.get("version") != _VERSION:
        raise InvalidArgumentError(
            "dh",
            f'a file of format "{_FORMAT}" version {_VERSION}',
            f"format {data.get('format')!r} version {data.get('version')!r}",
        )
    if data.get("units") != "SI":
        raise InvalidArgumentError(
            "units", '"SI" (m, rad, rad/s, rad/s^2, N m)', repr(data.get("units"))
        )
    links_data = _field(data, "links", "dh")
    if not isinstance(links_data, list):
        raise InvalidArgumentError("links", "a list of link objects", describe(links_data))
    links = []
    for i, entry in enumerate(links_data):
        where = f"links[{i}]"
        if not isinstance(entry, dict):
            raise InvalidArgumentError(where, "a link object", describe(entry))
        unknown = sorted(set(entry) - {"name", *_LINK_FIELDS})
        if unknown:
            raise InvalidArgumentError(
                where, f"fields among {['name', *_LINK_FIELDS]}", f"unknown fields {unknown}"
            )
        missing = [key for key in _REQUIRED_LINK_FIELDS if key not in entry]
        if missing:
            raise InvalidArgumentError(
                where, f"the fields {list(_REQUIRED_LINK_FIELDS)}", f"no field {missing[0]!r}"
            )
        values = {key: entry[key] for key in _LINK_FIELDS if key in entry}
        try:
            links.append(DHLink(name=entry.get("name"), **values))
        except InvalidArgumentError as exc:
            raise InvalidArgumentError(f"{where}.{exc.argument}", exc.expected, exc.got) from None
    return DHTable(
        links,
        convention=data.get("convention", "standard"),
        base=data.get("base"),
        tool=data.get("tool"),
    )


def _path(path: object) -> Path:
    if not isinstance(path, (str, os.PathLike)) or not str(path):
        raise InvalidArgumentError(
            "path", "a path to a JSON file (str or os.PathLike)", describe(path)
        )
    return Path(path)


def save_dh_table(table: DHTable, path: str | os.PathLike[str]) -> Path:
    """Write a D-H table to a JSON file (read it back with :func:`load_dh_table`).

    Args:
        table: The table.
        path: The file to write.

    Returns:
        The path written.

    Raises:
        InvalidArgumentError: ``table`` is not a DHTable, or ``path`` is not
            a path or cannot be written.

    Example:
        >>> import cukekin, tempfile, pathlib
        >>> table = cukekin.CucumberArm().dh
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "arm.json"
        >>> cukekin.load_dh_table(cukekin.save_dh_table(table, path)).links == table.links
        True
    """
    text = json.dumps(dh_table_to_dict(table), indent=2)
    target = _path(path)
    try:
        target.write_text(text + "\n")
    except OSError as exc:
        raise InvalidArgumentError("path", "a writable file path", f"{path!s} ({exc})") from None
    return target


def load_dh_table(path: str | os.PathLike[str]) -> DHTable:
    """Read a D-H table from a JSON file written by :func:`save_dh_table`.

    Args:
        path: The JSON file.

    Returns:
        The table.

    Raises:
        InvalidArgumentError: the file cannot be read (a path with a NUL byte
            included), is longer than 64 MiB (``MAX_URDF_BYTES``: at most that
            much is read), is not JSON (nested too deep, an integer of too many
            digits), or is not a D-H table (the message names the field).
    """
    text = read_text_capped(
        _path(path), "path", "a readable JSON file", cap=MAX_URDF_BYTES, cap_name="MAX_URDF_BYTES"
    )
    try:
        data = json.loads(text)
    except RecursionError:
        raise InvalidArgumentError(
            "path", "a JSON file nested a few levels deep", f"{path!s}: nested too deep"
        ) from None
    except ValueError as exc:  # JSONDecodeError, or an integer over Python's digit limit
        raise InvalidArgumentError("path", "a JSON file", f"{path!s}: {exc}") from None
    return dh_table_from_dict(data)
