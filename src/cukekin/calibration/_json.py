"""A calibration as JSON, in SI units, with both tables: `load` rebuilds both arms.

This module knows the file format, not the :class:`~cukekin.Calibration` class:
:meth:`Calibration.save` hands it the fields, :meth:`Calibration.load` the
constructor (so ``_result`` imports this module and never the other way).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Mapping
from typing import Any, TypeVar

import numpy as np

from .._errors import CukekinError, InvalidArgumentError
from .._validate import describe, read_text_capped, write_text_atomic
from ..cucumber._arm import CucumberArm
from ..model._arm import Arm
from ..model._dh import DHLink, DHTable
from ._csv import as_path
from ._parameter import CalibrationParameter

__all__ = ["MAX_CALIBRATION_BYTES", "load_calibration", "save_calibration"]

MAX_CALIBRATION_BYTES = 256 * 1024 * 1024
"""A calibration file larger than this [bytes] is refused by :func:`load_calibration`."""

_FORMAT = "cukekin.calibration"
_VERSION = 1

_T = TypeVar("_T")


def _table_json(table: DHTable) -> dict[str, Any]:
    links = [
        {
            "name": link.name,
            "a": link.a,
            "alpha": link.alpha,
            "d": link.d,
            "theta": link.theta,
            "lower": link.lower,
            "upper": link.upper,
            "velocity": link.velocity,
            "effort": link.effort,
            "acceleration": link.acceleration,
        }
        for link in table.links
    ]
    return {
        "convention": table.convention,
        "base": table.transform_dh0_to_base.tolist(),
        "tool": table.transform_tool_to_dhn.tolist(),
        "links": links,
    }


def _table_of(document: dict[str, Any]) -> DHTable:
    links = [DHLink(**link) for link in document["links"]]
    return DHTable(
        links, document["convention"], np.array(document["base"]), np.array(document["tool"])
    )


def _nominal_json(arm: Arm) -> dict[str, Any]:
    return {
        "kind": "cucumber" if isinstance(arm, CucumberArm) else "dh",  # the paper's arm
        "table": _table_json(arm.dh),
    }


def _nominal_of(document: dict[str, Any]) -> Arm:
    table = _table_of(document["table"])
    kind = document["kind"]
    if kind not in ("cucumber", "dh"):
        raise InvalidArgumentError("nominal.kind", "'cucumber' or 'dh'", describe(kind))
    if kind == "dh":
        return Arm(table)
    links = table.links
    if len(links) != 4:
        raise InvalidArgumentError(
            "nominal.table", "the 4 links of a cucumber arm", f"{len(links)} links"
        )
    return CucumberArm(
        l1=links[0].d,
        l2=links[1].a,
        l3=links[2].a,
        l4=links[3].a,
        lower=[link.lower for link in links],
        upper=[link.upper for link in links],
        vmax=[link.velocity for link in links],
        amax=[link.acceleration for link in links],
    )


def save_calibration(calibration: Mapping[str, Any], path: str | os.PathLike[str]) -> None:
    """Write a calibration's fields as JSON (SI units).

    Args:
        calibration: The fields of a :class:`~cukekin.Calibration` by name, and its ``rms``.
        path: The file to write.

    Raises:
        InvalidArgumentError: ``path`` is not a path or cannot be written.
    """
    target = as_path(path)
    document = {
        "format": _FORMAT,
        "version": _VERSION,
        "units": {"length": "m", "angle": "rad", "compliance": "rad/(N m)"},
        "nominal": _nominal_json(calibration["nominal"]),
        "table": _table_json(calibration["table"]),
        "transform_base_to_instrument": calibration["transform_base_to_instrument"].tolist(),
        "compliance": calibration["compliance"].tolist(),
        "compliant": calibration["compliant"],
        "parameters": [
            {
                "name": p.name,
                "value": p.value,
                "nominal": p.nominal,
                "standard_error": p.standard_error,
                "identified": p.identified,
            }
            for p in calibration["parameters"]
        ],
        "q": calibration["q"].tolist(),
        "positions": calibration["positions"].tolist(),
        "residuals": calibration["residuals"].tolist(),
        "residuals_nominal": calibration["residuals_nominal"].tolist(),
        "condition": calibration["condition"] if math.isfinite(calibration["condition"]) else None,
        "rank": calibration["rank"],
        "iterations": calibration["iterations"],
        "rms": calibration["rms"],
    }
    write_text_atomic(target, json.dumps(document, indent=1) + "\n", "path", "a writable file")


def _check_counts(document: dict[str, Any]) -> None:
    """Refuse a ``rank`` or ``iterations`` that is no JSON integer (1e20), or a rank too large."""
    parameters = document.get("parameters")
    most = len(parameters) if isinstance(parameters, list) else None
    for key in ("rank", "iterations"):
        value = document.get(key)
        if key not in document:
            continue  # reported as a missing field below
        if not isinstance(value, int) or isinstance(value, bool) or value < 0:
            raise InvalidArgumentError(key, "an integer >= 0", describe(value))
    rank = document.get("rank")
    if most is not None and isinstance(rank, int) and rank > most:
        raise InvalidArgumentError("rank", f"at most the {most} parameters", repr(rank))


def load_calibration(path: str | os.PathLike[str], build: Callable[..., _T]) -> _T:
    """Read a calibration :func:`save_calibration` wrote.

    Args:
        path: The JSON file.
        build: Makes the result from the fields by name (``Calibration``); an
            error it raises names ``path``.

    Returns:
        ``build(**fields)``.

    Raises:
        InvalidArgumentError: ``path`` cannot be read, is larger than
            :data:`MAX_CALIBRATION_BYTES`, or is not a complete calibration
            (``rank`` and ``iterations`` must be JSON integers, ``rank`` at
            most the number of parameters).
    """
    text = read_text_capped(
        as_path(path),
        "path",
        "a readable calibration JSON file",
        cap=MAX_CALIBRATION_BYTES,
        cap_name="MAX_CALIBRATION_BYTES",
    )
    try:
        document = json.loads(text)
    except (ValueError, RecursionError) as error:  # also huge integers
        raise InvalidArgumentError(
            "path", "a readable calibration JSON file", f"{path!s} ({error})"
        ) from None
    if not isinstance(document, dict) or document.get("format") != _FORMAT:
        raise InvalidArgumentError("path", f"a JSON file of format {_FORMAT!r}", f"{path!s}")
    try:
        _check_counts(document)
        condition = document["condition"]
        return build(
            nominal=_nominal_of(document["nominal"]),
            table=_table_of(document["table"]),
            transform_base_to_instrument=np.array(document["transform_base_to_instrument"]),
            compliance=np.array(document["compliance"]),
            parameters=tuple(CalibrationParameter(**p) for p in document["parameters"]),
            q=np.array(document["q"]),
            positions=np.array(document["positions"]),
            residuals=np.array(document["residuals"]),
            residuals_nominal=np.array(document["residuals_nominal"]),
            condition=math.inf if condition is None else condition,
            rank=document["rank"],  # Calibration refuses "5", 5.7 and true
            iterations=document["iterations"],
            compliant=document["compliant"],
        )
    except (KeyError, TypeError, ValueError, IndexError, CukekinError) as error:
        raise InvalidArgumentError(
            "path", "a complete calibration JSON file", f"{path!s} ({error})"
        ) from None
