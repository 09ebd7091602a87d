"""The cucumber arm's reachable workspace in the (r, z) plane."""

from __future__ import annotations

import math

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import FloatArray, RealLike
from .._validate import as_float, as_int, describe, frozen
from ._arm import CucumberArm

__all__ = ["joint_domain", "workspace_boundary"]


def _clip(
    polygon: list[tuple[float, float]], a: float, b: float, c: float
) -> list[tuple[float, float]]:
    """Keep the part of ``polygon`` with ``a t2 + b t3 <= c`` (Sutherland-Hodgman)."""
    out: list[tuple[float, float]] = []
    for k, p in enumerate(polygon):
        q = polygon[(k + 1) % len(polygon)]
        fp, fq = a * p[0] + b * p[1] - c, a * q[0] + b * q[1] - c
        if fp <= 0.0:
            out.append(p)
        if (fp < 0.0 < fq) or (fq < 0.0 < fp):
            s = fp / (fp - fq)
            out.append((p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])))
    return out


def _require_cucumber_arm(arm: object) -> CucumberArm:
    if not isinstance(arm, CucumberArm):
        raise InvalidArgumentError(
            "arm",
            "a CucumberArm (the workspace is that of the paper's 4-joint geometry)",
            describe(arm),
        )
    return arm


def joint_domain(arm: CucumberArm, pitch: RealLike = 0.0) -> list[tuple[float, float]]:
    """Corners of the (theta2, theta3) region the limits allow at this pitch [rad].

    The rectangle of the shoulder and elbow limits, cut by the wrist limits
    through theta4 = pitch - theta2 - theta3. Counter-clockwise; empty when no
    configuration satisfies all three limits.

    Args:
        arm: The cucumber arm.
        pitch: theta2 + theta3 + theta4 [rad].

    Returns:
        The polygon's corners ``(theta2, theta3)`` [rad].

    Raises:
        InvalidArgumentError: ``arm`` is not a CucumberArm, or ``pitch`` is
            not a real number.
        NonFiniteError: ``pitch`` is NaN or infinite.
    """
    arm = _require_cucumber_arm(arm)
    pitch = as_float(pitch, "pitch")
    lo, hi = arm.dh.lower.tolist(), arm.dh.upper.tolist()
    # Clipping is linear: scaling by a power of two is exact and keeps sums of
    # limits near float64's range from overflowing.
    largest = max(abs(v) for v in (*lo, *hi, pitch))
    shift = 0 if largest < 2.0**500 else math.frexp(largest)[1] + 2
    lo, hi = [math.ldexp(v, -shift) for v in lo], [math.ldexp(v, -shift) for v in hi]
    pitch = math.ldexp(pitch, -shift)
    poly = [(lo[1], lo[2]), (hi[1], lo[2]), (hi[1], hi[2]), (lo[1], hi[2])]
    poly = _clip(poly, 1.0, 1.0, pitch - lo[3])  # theta4 >= lo4
    if poly:
        poly = _clip(poly, -1.0, -1.0, hi[3] - pitch)  # theta4 <= hi4
    return [(math.ldexp(t2, shift), math.ldexp(t3, shift)) for t2, t3 in poly]


def workspace_boundary(arm: CucumberArm, *, pitch: RealLike = 0.0, samples: int = 64) -> FloatArray:
    """Boundary of the reachable set in the arm's vertical plane.

    The image, under the planar FK, of the boundary of :func:`joint_domain`.
    With the paper's limits the elbow stays on one side of straight
    (theta3 <= 0), the map is one-to-one on the domain and this curve is the
    exact boundary; where an elbow range spans 0 it is the outline of the
    image, which may then fold.

    Args:
        arm: The cucumber arm.
        pitch: theta2 + theta3 + theta4 [rad].
        samples: Points per polygon edge (2 to 1e6).

    Returns:
        Closed curve ``(r, z)`` [m], shape ``(K, 2)``, first point repeated
        last; r is the horizontal distance from the waist axis, z the height.
        Shape ``(0, 2)`` when no configuration satisfies the limits.
        Read-only.

    Raises:
        InvalidArgumentError: ``arm`` is not a CucumberArm, ``pitch`` is not a
            real number, or ``samples`` is not an integer from 2 to 1e6.
        NonFiniteError: ``pitch`` is NaN or infinite.
    """
    arm = _require_cucumber_arm(arm)
    pitch = as_float(pitch, "pitch")
    samples = as_int(samples, "samples", minimum=2, maximum=1_000_000)
    poly = joint_domain(arm, pitch)
    if not poly:
        return frozen(np.zeros((0, 2)))
    s = np.linspace(0.0, 1.0, samples, endpoint=False)
    edges = []
    for k, p in enumerate(poly):
        q = poly[(k + 1) % len(poly)]
        # (1 - s) p + s q: no overflow of q - p for limits near float64's range
        edges.append(np.column_stack([(1 - s) * p[0] + s * q[0], (1 - s) * p[1] + s * q[1]]))
    angles = np.vstack([*edges, edges[0][:1]])
    l1, l2, l3, l4 = arm.lengths
    t2, t3 = angles[:, 0], angles[:, 1]
    with np.errstate(over="ignore"):
        t23 = t2 + t3
    wide = ~np.isfinite(t23)  # limits near float64's range: the angle-sum formulas
    safe = np.where(wide, 0.0, t23)
    cos23, sin23 = np.cos(safe), np.sin(safe)
    if wide.any():
        c2, s2, c3, s3 = np.cos(t2[wide]), np.sin(t2[wide]), np.cos(t3[wide]), np.sin(t3[wide])
        cos23[wide], sin23[wide] = c2 * c3 - s2 * s3, s2 * c3 + c2 * s3
    r = l2 * np.cos(t2) + l3 * cos23 + l4 * math.cos(pitch)
    z = l1 + l2 * np.sin(t2) + l3 * sin23 + l4 * math.sin(pitch)
    return frozen(np.column_stack([r, z]))
