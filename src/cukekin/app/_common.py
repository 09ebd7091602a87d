"""What the commands share: the arm from the options, limit checks, JSON and IK messages."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import CucumberArm, CucumberIKSolution, IKStatus, UnreachableTarget
from ._units import CliError, Units, number

__all__ = ["MAX_LENGTH", "dump", "make_arm", "require_within", "unreachable"]

MAX_LENGTH = 1e3
"""[m] The longest link the command line accepts (a kilometre: no arm, but no overflow)."""


def make_arm(args: argparse.Namespace, units: Units) -> CucumberArm:
    """The cucumber arm with the geometry and limits the options override."""
    kwargs: dict[str, Any] = {}
    for name in ("l1", "l2", "l3", "l4"):
        value = getattr(args, name, None)
        if value is None:
            continue
        metres = value / units.metre
        if not metres <= MAX_LENGTH:
            raise CliError(
                f"argument --{name}: expected a length of at most "
                f"{number(MAX_LENGTH * units.metre)} {units.length}, got {number(value)}"
            )
        kwargs[name] = metres
    for name in ("vmax", "amax"):
        value = getattr(args, name, None)
        if value is not None:
            kwargs[name] = value / units.radian
    return CucumberArm(**kwargs)


def require_within(arm: CucumberArm, q: Sequence[float], name: str, units: Units) -> None:
    """Refuse joint angles [rad] outside the arm's limits, in the user's units."""
    for joint, value, lower, upper in zip(arm.joint_names, q, arm.lower, arm.upper, strict=True):
        if not lower <= value <= upper:
            raise CliError(
                f"--{name}: {joint} = {units.angle_text(value)} is outside its limits "
                f"[{number(lower * units.radian)}, {number(upper * units.radian)}] {units.angle}"
            )


def _strict(value: Any) -> Any:
    """Lists and floats for JSON, NaN and infinities as null."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, list | tuple):
        return [_strict(v) for v in value]
    if isinstance(value, dict):
        return {k: _strict(v) for k, v in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def dump(document: Any) -> None:
    """One line of strict JSON (null, never NaN) on stdout."""
    sys.stdout.write(json.dumps(_strict(document), allow_nan=False) + "\n")


def unreachable(arm: CucumberArm, solution: CucumberIKSolution, units: Units) -> str:
    """Why the single target of ``solution`` has no solution, in the user's units."""
    target = np.asarray(solution.target, dtype=float).reshape(-1)
    where = f"target {units.lengths(target)}"
    status = IKStatus(int(np.asarray(solution.status).reshape(-1)[0]))
    if status == IKStatus.OUT_OF_REACH:
        _, l2, l3, _ = arm.lengths
        return (
            f"{where} is out of reach: the wrist point must lie "
            f"{number(abs(l2 - l3) * units.metre)} .. {number((l2 + l3) * units.metre)} "
            f"{units.length} from the shoulder (pitch {units.angle_text(float(solution.pitch))})"
        )
    try:
        arm.ik(target, pitch=solution.pitch, strict=True)
    except UnreachableTarget as error:
        if error.joint is not None and error.limit is not None:
            lower, upper = error.limit
            return (
                f"{where} is unreachable: every solution has the {error.joint} outside its "
                f"limits [{number(lower * units.radian)}, {number(upper * units.radian)}] "
                f"{units.angle}"
            )
    return f"{where} is unreachable ({status.name})"
