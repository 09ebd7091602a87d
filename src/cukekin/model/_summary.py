"""The readable summary of an arm that ``print(arm)`` shows: joints, limits, rates."""

from __future__ import annotations

import math
from typing import Any

from .._typing import FloatArray

__all__ = ["summary"]

_PRISMATIC = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")


def _number(value: float, scale: float) -> str:
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value * scale:.4g}"


def summary(
    head: str,
    model: Any,
    joint_names: tuple[str, ...],
    lower: FloatArray,
    upper: FloatArray,
    vmax: FloatArray,
    amax: FloatArray,
) -> str:
    """``head``, then one line per joint: its name, kind, limits and rate limits.

    Revolute joints are shown in degrees, prismatic ones in metres (the values
    the arm holds are SI: rad and m); an unbounded joint shows ``-inf``/``inf``.

    Args:
        head: The first line.
        model: The arm's ``pinocchio.Model``.
        joint_names: The moving joints' names.
        lower: Lower position limits [rad or m], shape ``(nq,)``.
        upper: Upper position limits [rad or m], shape ``(nq,)``.
        vmax: Velocity limits [rad/s or m/s], shape ``(nv,)``.
        amax: Acceleration limits [rad/s^2 or m/s^2], shape ``(nv,)``.

    Returns:
        The text, lines joined by newlines (no trailing newline).
    """
    width = max([16, *(len(name) for name in joint_names)])  # the longest name fits
    kinds = "kind"
    rows = [
        head,
        f"  {'joint':<{width}} {kinds:<10} {'lower':>9} {'upper':>9} {'vmax/s':>9} {'amax/s2':>9}",
    ]
    names = set(joint_names)
    for j, joint in enumerate(model.joints):
        if j == 0 or joint.nq == 0 or model.names[j] not in names:
            continue
        iq, iv = int(joint.idx_q), int(joint.idx_v)
        prismatic = joint.shortname() in _PRISMATIC
        kind = "prismatic" if prismatic else "revolute" if joint.nq == 1 else "continuous"
        unit = "m" if prismatic else "deg"
        scale = 1.0 if prismatic else 180.0 / math.pi
        cells = [
            _number(float(lower[iq]), scale) if joint.nq == 1 else "-inf",
            _number(float(upper[iq]), scale) if joint.nq == 1 else "inf",
            _number(float(vmax[iv]), scale),
            _number(float(amax[iv]), scale),
        ]
        rows.append(
            f"  {model.names[j]:<{width}} {kind:<10} "
            + " ".join(f"{cell:>9}" for cell in cells)
            + f"  [{unit}]"
        )
    return "\n".join(rows)
