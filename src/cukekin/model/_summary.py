"""The readable summary of an arm that ``print(arm)`` shows: joints, limits, rates."""

from __future__ import annotations

import math

from ._arm_like import ArmLike

__all__ = ["summary"]

_PRISMATIC = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")


def _number(value: float, scale: float) -> str:
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value * scale:.4g}"


def summary(arm: ArmLike, head: str) -> str:
    """``head``, then one line per joint: its name, kind, limits and rate limits.

    Revolute joints are shown in degrees, prismatic ones in metres (the values
    the arm holds are SI: rad and m); an unbounded joint shows ``-inf``/``inf``.

    Args:
        arm: The arm.
        head: The first line.

    Returns:
        The text, lines joined by newlines (no trailing newline).
    """
    model = arm.model
    width = max([16, *(len(name) for name in arm.joint_names)])  # the longest name fits
    kinds = "kind"
    rows = [
        head,
        f"  {'joint':<{width}} {kinds:<10} {'lower':>9} {'upper':>9} {'vmax/s':>9} {'amax/s2':>9}",
    ]
    lower, upper = arm.lower, arm.upper
    vmax, amax = arm.velocity_limit, arm.acceleration_limit
    names = set(arm.joint_names)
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
