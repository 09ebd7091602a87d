"""Commanded against measured: joint errors, tool error, and joint-offset estimates.

The paper measured the angles its motors reached with a FaroArm and found the
four joint errors summed to within about 4 deg; it proposes compensating the
joints. This module measures those errors, maps them to the tool (exactly by
FK and to first order through the Jacobian) and estimates constant joint
offsets by least squares, the first step toward that compensation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._errors import InvalidArgumentError, ShapeError
from ._typing import FloatArray
from ._validate import describe
from .model._arm import Arm

__all__ = ["OffsetEstimate", "PoseError", "estimate_joint_offsets", "pose_error"]


@dataclass(frozen=True, eq=False)
class PoseError:
    """Errors of reached configurations against commanded ones.

    Attributes:
        joint: Measured minus commanded [rad], shape ``(..., n)``.
        summed: Sum of the absolute joint errors [rad], shape ``(...)`` (the
            paper's figure of merit).
        tool: Tool displacement FK(measured) - FK(commanded) [m], ``(..., 3)``.
        tool_first_order: Its first-order estimate J(commanded) @ joint [m].
    """

    joint: FloatArray
    summed: FloatArray
    tool: FloatArray
    tool_first_order: FloatArray

    @property
    def tool_distance(self) -> FloatArray:
        """``|tool|`` [m], shape ``(...)``."""
        return np.asarray(np.linalg.norm(self.tool, axis=-1))


def pose_error(arm: Arm, q_command: Any, q_measured: Any) -> PoseError:
    """Joint and tool errors of measured configurations.

    Args:
        arm: The arm.
        q_command: Commanded joint angles [rad], shape ``(n,)`` or ``(..., n)``.
        q_measured: Measured joint angles [rad], same shape.

    Returns:
        A :class:`PoseError`.
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm", describe(arm))
    command = arm.check_q(q_command, "q_command")
    measured = arm.check_q(q_measured, "q_measured")
    if command.shape != measured.shape:
        raise ShapeError(
            "q_measured", f"shape {command.shape} like q_command", f"shape {measured.shape}"
        )
    joint = measured - command
    tool = arm.fk(measured)[..., :3, 3] - arm.fk(command)[..., :3, 3]
    first = np.einsum("...ij,...j->...i", arm.jacobian(command)[..., :3, :], joint)
    return PoseError(joint, np.abs(joint).sum(axis=-1), tool, first)


@dataclass(frozen=True, eq=False)
class OffsetEstimate:
    """Constant joint offsets that best explain measurements.

    Attributes:
        offsets: Estimated offsets [rad], ``(n,)``: the joints sit at
            ``q_command + offsets``.
        residual_rms: RMS of what the offsets leave unexplained ([m] for
            positions, [rad] for joint angles).
        condition: Condition number of the least-squares problem (large: the
            poses do not tell the offsets apart; measure more varied poses).
        iterations: Gauss-Newton iterations (0 for joint angles).
    """

    offsets: FloatArray
    residual_rms: float
    condition: float
    iterations: int


def estimate_joint_offsets(
    arm: Arm,
    q_command: Any,
    *,
    q_measured: Any = None,
    positions: Any = None,
    iterations: int = 20,
) -> OffsetEstimate:
    """Least-squares joint offsets from several measured poses.

    With measured joint angles the estimate is their mean error (the linear
    least-squares solution). With measured tool positions (a coordinate
    measuring arm), Gauss-Newton on ``FK(q_command + offsets) = positions``,
    stacking the position Jacobians of every pose.

    Args:
        arm: The arm.
        q_command: Commanded configurations [rad], shape ``(K, n)``.
        q_measured: Measured configurations [rad], shape ``(K, n)``; or
        positions: Measured tool positions in the base frame [m], ``(K, 3)``.
        iterations: Gauss-Newton iterations at most.

    Returns:
        An :class:`OffsetEstimate`.
    """
    command = arm.check_q(q_command, "q_command")
    if command.ndim != 2:
        raise ShapeError("q_command", f"shape (K, {arm.n})", f"shape {command.shape}")
    if (q_measured is None) == (positions is None):
        raise InvalidArgumentError(
            "q_measured", "exactly one of q_measured and positions", "both or neither"
        )
    if q_measured is not None:
        measured = arm.check_q(q_measured, "q_measured")
        if measured.shape != command.shape:
            raise ShapeError("q_measured", f"shape {command.shape}", f"shape {measured.shape}")
        error = measured - command
        offsets = error.mean(axis=0)
        rms = float(np.sqrt(((error - offsets) ** 2).mean()))
        return OffsetEstimate(offsets, rms, 1.0, 0)
    points = np.asarray(positions, dtype=np.float64)
    if points.shape != (command.shape[0], 3) or not np.isfinite(points).all():
        raise ShapeError(
            "positions", f"finite values of shape ({command.shape[0]}, 3)", f"shape {points.shape}"
        )
    offsets = np.zeros(arm.n)
    done = 0
    condition = np.inf
    while done < iterations:
        done += 1
        q = command + offsets
        residual = (points - arm.fk(q)[:, :3, 3]).reshape(-1)
        jac = arm.jacobian(q)[:, :3, :].reshape(-1, arm.n)
        step, *_ = np.linalg.lstsq(jac, residual, rcond=None)
        singular = np.linalg.svd(jac, compute_uv=False)
        condition = float(singular[0] / singular[-1]) if singular[-1] > 0 else np.inf
        offsets = offsets + step
        if np.abs(step).max() < 1e-14:
            break
    residual = points - arm.fk(command + offsets)[:, :3, 3]
    return OffsetEstimate(offsets, float(np.sqrt((residual**2).mean())), condition, done)
