"""A row plan as JSON: ``{"format": "cukekin-row-plan", "version": 1, ...}``.

Everything but the arm is written: the rail, the fruit, the stops with their
fruit, order and joint values, the options. The trajectories are not: they are
planned again from the joint values (:func:`cukekin.plan_cycle` is
deterministic), so a loaded plan gives the same set-points.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any

import numpy as np

from .._errors import CukekinError, InvalidArgumentError
from .._validate import as_float, as_float_array, frozen, read_text_capped
from ..model import Arm
from ._rail import Rail

__all__ = ["MAX_PLAN_BYTES", "load_plan", "plan_from_json", "plan_to_json", "save_plan"]

MAX_PLAN_BYTES = 64 * 1024 * 1024
"""The largest plan file :meth:`RowPlan.load` reads [bytes]."""
GRASP_TOLERANCE = 1e-3
"""How far [m] a loaded plan's grasp may put the tool from its fruit (with an arm given)."""
_FORMAT = "cukekin-row-plan"
_VERSION = 1


def plan_to_json(plan: Any) -> str:
    """The plan (a :class:`~cukekin.RowPlan`) as JSON text."""
    rail = plan.rail
    data = {
        "format": _FORMAT,
        "version": _VERSION,
        "rail": {
            "points": rail.points.tolist(),
            "s_min": rail.s_min,
            "s_max": rail.s_max,
            "transform_base_to_carriage": rail.transform_base_to_carriage.tolist(),
        },
        "fruit": plan.fruit.tolist(),
        "names": list(plan.names),
        "stops": [
            {
                "s": stop.s,
                "fruit": list(stop.fruit),
                "q_grasp": stop.q_grasp.tolist(),
                "q_pre": stop.q_pre.tolist(),
                "cycle_time": stop.cycle_time,
                "via_home": list(stop.via_home),
            }
            for stop in plan.stops
        ],
        "unreachable": {str(i): why for i, why in plan.unreachable.items()},
        "home": plan.home.tolist(),
        "law": plan.law,
        "vmax": plan.vmax.tolist(),
        "amax": plan.amax.tolist(),
        "approach": plan.approach,
        "dwell": plan.dwell,
        "speed": plan.speed,
        "stop_time": plan.stop_time,
        "method": plan.method,
    }
    return json.dumps(data, allow_nan=False)


def save_plan(plan: Any, path: str | os.PathLike[str]) -> None:
    """Write :func:`plan_to_json` to ``path``."""
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidArgumentError("path", "a file path (str or os.PathLike)", type(path).__name__)
    text = plan_to_json(plan)
    try:
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(text)
    except OSError as exc:
        raise InvalidArgumentError(
            "path", "a writable file", f"{os.fspath(path)!r} ({exc})"
        ) from None


def _unique(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise InvalidArgumentError(
                "text", "plan JSON without repeated keys", f"the key {key!r} twice"
            )
        out[key] = value
    return out


def _field(data: dict[str, Any], key: str, kind: type | tuple[type, ...]) -> Any:
    if key not in data:
        raise InvalidArgumentError(f"text.{key}", "present", "missing")
    value = data[key]
    if isinstance(value, bool) and bool not in (kind if isinstance(kind, tuple) else (kind,)):
        raise InvalidArgumentError(f"text.{key}", f"a {kind}", repr(value))
    if not isinstance(value, kind):
        raise InvalidArgumentError(
            f"text.{key}", f"a {getattr(kind, '__name__', kind)}", type(value).__name__
        )
    return value


def _number(data: dict[str, Any], key: str, **limits: Any) -> float:
    return as_float(_field(data, key, (int, float)), f"text.{key}", **limits)


def plan_from_json(text: str, arm: Arm | None = None) -> dict[str, Any]:
    """The fields of a plan from :func:`plan_to_json`'s text (``stops``: StopPlan fields).

    Raises:
        InvalidArgumentError: not such JSON, or a missing or bad field (named); with
            ``arm``, rates above its limits, joint values outside them, or a grasp
            more than :data:`GRASP_TOLERANCE` from its fruit.
    """
    try:
        data = json.loads(text, object_pairs_hook=_unique, parse_constant=_no_constant)
    except CukekinError:
        raise
    except RecursionError:
        raise InvalidArgumentError("text", "plan JSON", "JSON nested too deeply") from None
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError("text", "plan JSON", str(exc)) from None
    if not isinstance(data, dict) or data.get("format") != _FORMAT:
        raise InvalidArgumentError("text", f'JSON with "format": "{_FORMAT}"', type(data).__name__)
    version = data.get("version")
    if type(version) is not int or version != _VERSION:
        raise InvalidArgumentError("text.version", f"the integer {_VERSION}", repr(version))
    r = _field(data, "rail", dict)
    rail = Rail(
        as_float_array(_field(r, "points", list), "text.rail.points"),
        s_min=_number(r, "s_min"),
        s_max=_number(r, "s_max"),
        transform_base_to_carriage=as_float_array(
            _field(r, "transform_base_to_carriage", list), "text.rail.transform_base_to_carriage"
        ),
    )
    fruit = as_float_array(_field(data, "fruit", list), "text.fruit", last=3)
    if fruit.ndim != 2:
        raise InvalidArgumentError("text.fruit", "a list of [x, y, z]", f"shape {fruit.shape}")
    count = fruit.shape[0]
    names = _field(data, "names", list)
    if len(names) != count or not all(isinstance(n, str) for n in names):
        raise InvalidArgumentError("text.names", f"{count} strings", repr(names)[:80])
    home = as_float_array(_field(data, "home", list), "text.home")
    n = home.size
    if home.shape != (n,) or n == 0 or (arm is not None and n != arm.n):
        raise InvalidArgumentError(
            "text.home",
            f"one value per joint{'' if arm is None else f' ({arm.n})'}",
            f"shape {home.shape}",
        )
    law = _field(data, "law", str)
    if law not in ("time-optimal", "cycloid"):
        raise InvalidArgumentError("text.law", "'time-optimal' or 'cycloid'", repr(law))
    limits = {}
    for key in ("vmax", "amax"):
        value = as_float_array(_field(data, key, list), f"text.{key}")
        if value.shape != (n,) or not (value > 0).all():
            raise InvalidArgumentError(f"text.{key}", f"{n} limits > 0", str(value.tolist())[:80])
        limits[key] = frozen(value)
    stops: list[dict[str, Any]] = []
    seen: set[int] = set()
    for k, item in enumerate(_field(data, "stops", list)):
        if not isinstance(item, dict):
            raise InvalidArgumentError(f"text.stops[{k}]", "an object", type(item).__name__)
        picked = _field(item, "fruit", list)
        if not all(type(i) is int and 0 <= i < count and i not in seen for i in picked) or len(
            set(picked)
        ) != len(picked):
            raise InvalidArgumentError(
                f"text.stops[{k}].fruit",
                f"fruit indices in [0, {count}), each once in the plan",
                repr(picked)[:80],
            )
        seen.update(picked)
        qs = []
        for key in ("q_grasp", "q_pre"):
            q = (
                as_float_array(_field(item, key, list), f"text.stops[{k}].{key}")
                if picked
                else np.zeros((0, n))
            )
            if q.shape != (len(picked), n):
                raise InvalidArgumentError(
                    f"text.stops[{k}].{key}", f"shape ({len(picked)}, {n})", f"shape {q.shape}"
                )
            qs.append(frozen(q))
        s = _number(item, "s", minimum=rail.s_min, maximum=rail.s_max, unit="m")
        stops.append(
            {
                "s": s,
                "fruit": tuple(picked),
                "q_grasp": qs[0],
                "q_pre": qs[1],
                "cycle_time": _number(item, "cycle_time", nonnegative=True),
                "via_home": _flags(item, len(picked), k),
            }
        )
    unreachable_items = _field(data, "unreachable", dict)
    unreachable = {}
    for key, why in unreachable_items.items():
        if (
            not (key.isascii() and key.isdigit())
            or not 0 <= int(key) < count
            or int(key) in seen
            or not isinstance(why, str)
        ):
            raise InvalidArgumentError(
                "text.unreachable", "{fruit index: reason} of fruit no stop picks", repr(key)
            )
        unreachable[int(key)] = why
    if len(seen) + len(unreachable) != count:
        raise InvalidArgumentError(
            "text.stops",
            "every fruit picked by a stop or listed unreachable",
            f"{count - len(seen) - len(unreachable)} fruit neither",
        )
    method = _field(data, "method", str)
    if arm is not None:
        _check_arm(arm, rail, fruit, stops, home, limits)
    return dict(
        rail=rail,
        fruit=frozen(np.array(fruit)),
        names=tuple(names),
        stops=tuple(stops),
        unreachable=unreachable,
        home=frozen(home),
        law=law,
        vmax=limits["vmax"],
        amax=limits["amax"],
        approach=_number(data, "approach", positive=True),
        dwell=_number(data, "dwell", nonnegative=True),
        speed=_number(data, "speed", positive=True),
        stop_time=_number(data, "stop_time", nonnegative=True),
        method=method,
        arm=arm,
    )


def _check_arm(
    arm: Arm,
    rail: Rail,
    fruit: np.ndarray,
    stops: list[dict[str, Any]],
    home: np.ndarray,
    limits: dict[str, np.ndarray],
) -> None:
    """Refuse a plan this arm must not run (a file edited by hand, or another arm's plan).

    Rates above its limits, joints outside them, or grasps that miss their fruit.
    """
    slack = 1.0 + 1e-9
    for key, own in (("vmax", arm.velocity_limit), ("amax", arm.acceleration_limit)):
        if not (limits[key] <= np.asarray(own) * slack).all():
            raise InvalidArgumentError(
                f"text.{key}",
                f"limits within the arm's {np.asarray(own).tolist()}",
                str(limits[key].tolist())[:80],
            )
    lower, upper = arm.lower, arm.upper
    for k, stop in enumerate(stops):
        for key in ("q_grasp", "q_pre"):
            q = stop[key]
            if q.size and not ((q >= lower - 1e-9) & (q <= upper + 1e-9)).all():
                raise InvalidArgumentError(
                    f"text.stops[{k}].{key}", "joint values within the arm's limits", "others"
                )
        if stop["fruit"]:
            tool = rail.tool_to_greenhouse(arm, stop["s"], stop["q_grasp"])[..., :3, 3]
            miss = np.linalg.norm(tool - fruit[list(stop["fruit"])], axis=-1)
            if not (miss <= GRASP_TOLERANCE).all():
                raise InvalidArgumentError(
                    f"text.stops[{k}].q_grasp",
                    f"grasps within {GRASP_TOLERANCE * 1e3:g} mm of their fruit",
                    f"one {float(miss.max()) * 1e3:.4g} mm off",
                )
    if not ((home >= lower - 1e-9) & (home <= upper + 1e-9)).all():
        raise InvalidArgumentError("text.home", "joint values within the arm's limits", "others")


def _flags(item: dict[str, Any], count: int, k: int) -> tuple[bool, ...]:
    flags = _field(item, "via_home", list)
    if len(flags) != count or not all(type(f) is bool for f in flags):
        raise InvalidArgumentError(
            f"text.stops[{k}].via_home", f"{count} booleans", repr(flags)[:80]
        )
    return tuple(flags)


def _no_constant(name: str) -> float:
    raise InvalidArgumentError("text", "plan JSON with finite numbers", name)
    return math.nan  # pragma: no cover


def load_plan(path: str | os.PathLike[str], arm: Arm | None = None) -> dict[str, Any]:
    """The fields of a plan file (at most :data:`MAX_PLAN_BYTES`, never a FIFO or a folder)."""
    text = read_text_capped(
        path, "path", "a readable row-plan file", cap=MAX_PLAN_BYTES, cap_name="MAX_PLAN_BYTES"
    )
    return plan_from_json(text, arm)
