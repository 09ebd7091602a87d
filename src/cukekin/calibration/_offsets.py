"""Commanded against measured: joint errors, tool error, and joint-offset estimates.

The paper measured the angles its motors reached with a FaroArm and found the
four joint errors summed to within about 4 deg; it proposes compensating the
joints. This module measures those errors, maps them to the tool (exactly by
FK and to first order through the Jacobian) and estimates constant joint
offsets by least squares, the first step toward that compensation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._errors import InvalidArgumentError, NonFiniteError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import MAX_LENGTH, as_float, as_float_array, as_int, describe, frozen, frozen_copy
from ..model._arm import Arm

__all__ = ["OffsetEstimate", "PoseError", "estimate_joint_offsets", "pose_error"]


def _finite_array(value: object, name: str, ndim_min: int = 0) -> FloatArray:
    array = frozen_copy(as_float_array(value, name))
    if array.ndim < ndim_min:
        raise ShapeError(name, f"at least {ndim_min} axes", f"shape {array.shape}")
    return array


@dataclass(frozen=True, eq=False)
class PoseError:
    """Errors of reached configurations against commanded ones.

    Validates itself; the arrays are read-only copies (never views of what
    was passed in).

    Attributes:
        joint: Measured minus commanded [rad], shape ``(..., n)``.
        summed: Sum of the absolute joint errors [rad], shape ``(...)`` (the
            paper's figure of merit).
        tool: Tool displacement FK(measured) - FK(commanded) [m], ``(..., 3)``.
        tool_first_order: Its first-order estimate J(commanded) @ joint [m].

    Raises:
        ShapeError: the shapes do not agree.
        NonFiniteError: a value is NaN or infinite.
        InvalidArgumentError: ``summed`` is negative.
    """

    joint: FloatArray
    summed: FloatArray
    tool: FloatArray
    tool_first_order: FloatArray

    def __post_init__(self) -> None:
        joint = _finite_array(self.joint, "joint", ndim_min=1)
        batch = joint.shape[:-1]
        summed = _finite_array(self.summed, "summed")
        tool = _finite_array(self.tool, "tool")
        first = _finite_array(self.tool_first_order, "tool_first_order")
        if joint.shape[-1] == 0:
            raise ShapeError("joint", "shape (..., n) with n >= 1", f"shape {joint.shape}")
        if summed.shape != batch:
            raise ShapeError("summed", f"shape {batch} like joint[..., 0]", f"shape {summed.shape}")
        for name, array in (("tool", tool), ("tool_first_order", first)):
            if array.shape != (*batch, 3):
                raise ShapeError(name, f"shape {(*batch, 3)}", f"shape {array.shape}")
        if (summed < 0.0).any():
            raise InvalidArgumentError("summed", "sums of absolute errors (>= 0)", "a negative")
        for name, array in (
            ("joint", joint),
            ("summed", summed),
            ("tool", tool),
            ("tool_first_order", first),
        ):
            object.__setattr__(self, name, array)

    @property
    def tool_distance(self) -> FloatArray:
        """``|tool|`` [m], shape ``(...)``."""
        return frozen(np.asarray(np.linalg.norm(self.tool, axis=-1)))


def _require_arm(arm: object) -> Arm:
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm (e.g. cukekin.CucumberArm())", describe(arm))
    return arm


def _difference(measured: FloatArray, command: FloatArray) -> FloatArray:
    with np.errstate(over="ignore", invalid="ignore"):
        joint = measured - command
    if not np.isfinite(joint).all():
        raise NonFiniteError(
            "q_measured",
            "angles whose difference from q_command is finite",
            "a difference beyond float64's range",
        )
    return joint


def pose_error(arm: Arm, q_command: ArrayLike, q_measured: ArrayLike) -> PoseError:
    """Joint and tool errors of measured configurations.

    Args:
        arm: The arm.
        q_command: Commanded joint angles [rad], shape ``(n,)`` or ``(..., n)``.
        q_measured: Measured joint angles [rad], same shape.

    Returns:
        A :class:`PoseError`.

    Raises:
        InvalidArgumentError: ``arm`` is not an Arm, or the angles are not
            real numbers.
        ShapeError: the shapes are not ``(..., n)`` or differ.
        NonFiniteError: NaN or infinite angles, or errors too large to be
            represented (the first-order estimate overflows).
    """
    arm = _require_arm(arm)
    command = arm.check_q(q_command, "q_command")
    measured = arm.check_q(q_measured, "q_measured")
    if command.shape != measured.shape:
        raise ShapeError(
            "q_measured", f"shape {command.shape} like q_command", f"shape {measured.shape}"
        )
    joint = _difference(measured, command)
    tool = arm.fk(measured)[..., :3, 3] - arm.fk(command)[..., :3, 3]
    with np.errstate(over="ignore", invalid="ignore"):
        summed = np.abs(joint).sum(axis=-1)
        first = np.einsum("...ij,...j->...i", arm.jacobian(command)[..., :3, :], joint)
    if not (np.isfinite(first).all() and np.isfinite(summed).all()):
        raise NonFiniteError(
            "q_measured",
            "angles near q_command (their first-order tool error is finite)",
            "errors whose first-order estimate overflows",
        )
    return PoseError(joint, summed, tool, first)


@dataclass(frozen=True, eq=False)
class OffsetEstimate:
    """Constant joint offsets that best explain measurements.

    Validates itself; ``offsets`` is a read-only copy.

    Attributes:
        offsets: Estimated offsets [rad], ``(n,)``: the joints sit at
            ``q_command + offsets``.
        residual_rms: RMS of what the offsets leave unexplained ([m] for
            positions, [rad] for joint angles).
        condition: Condition number of the least-squares problem (large: the
            poses do not tell the offsets apart; measure more varied poses);
            >= 1, infinite for a rank-deficient problem.
        iterations: Gauss-Newton iterations (0 for joint angles).

    Raises:
        ShapeError: ``offsets`` is not one value per joint.
        NonFiniteError: NaN or infinite offsets or residual.
        InvalidArgumentError: a negative residual, a condition below 1 or NaN,
            or a negative iteration count.
    """

    offsets: FloatArray
    residual_rms: float
    condition: float
    iterations: int

    def __post_init__(self) -> None:
        offsets = _finite_array(self.offsets, "offsets")
        if offsets.ndim != 1 or offsets.size == 0:
            raise ShapeError("offsets", "shape (n,) with n >= 1", f"shape {offsets.shape}")
        rms = as_float(self.residual_rms, "residual_rms", nonnegative=True)
        condition = self.condition
        if not (isinstance(condition, float) and condition == math.inf):
            condition = as_float(condition, "condition", minimum=1.0)
        object.__setattr__(self, "offsets", offsets)
        object.__setattr__(self, "residual_rms", rms)
        object.__setattr__(self, "condition", float(condition))
        object.__setattr__(self, "iterations", as_int(self.iterations, "iterations", minimum=0))


def _rms(values: FloatArray, centre: FloatArray | float = 0.0) -> float:
    """RMS of ``values - centre`` without overflow (``|centre| <= max|values|``)."""
    scale = float(np.abs(values).max()) if values.size else 0.0
    if scale == 0.0:
        return 0.0
    deviation = values / scale - np.asarray(centre) / scale
    return scale * math.sqrt(float(np.mean(deviation**2)))


def _wrap(angles: FloatArray) -> FloatArray:
    """Angles in [-pi, pi): a revolute offset and the same plus 2 pi k are one offset."""
    wrapped: FloatArray = np.remainder(angles + math.pi, 2.0 * math.pi) - math.pi
    return wrapped


def estimate_joint_offsets(
    arm: Arm,
    q_command: ArrayLike,
    *,
    q_measured: ArrayLike | None = None,
    positions: ArrayLike | None = None,
    iterations: int = 20,
) -> OffsetEstimate:
    """Least-squares joint offsets from several measured poses.

    With measured joint angles the estimate is their mean error (the linear
    least-squares solution). With measured tool positions (a coordinate
    measuring arm), Gauss-Newton on ``FK(q_command + offsets) = positions``,
    stacking the position Jacobians of every pose; offsets are kept in
    [-pi, pi) (revolute joints).

    Args:
        arm: The arm.
        q_command: Commanded configurations [rad], shape ``(K, n)``, K >= 1.
        q_measured: Measured configurations [rad], shape ``(K, n)``; or
        positions: Measured tool positions in the base frame [m], ``(K, 3)``
            with 3 K >= n (enough equations for the n offsets), coordinates
            within +-1e6 m.
        iterations: Gauss-Newton iterations at most (1 to 10000).

    Returns:
        An :class:`OffsetEstimate`.

    Raises:
        InvalidArgumentError: ``arm`` is not an Arm; not exactly one of
            ``q_measured`` and ``positions``; too few poses; bad
            ``iterations``; positions out of range.
        ShapeError: the shapes do not agree.
        NonFiniteError: NaN or infinite values, or angle errors too large
            to be represented.
    """
    arm = _require_arm(arm)
    command = arm.check_q(q_command, "q_command")
    if command.ndim != 2 or command.shape[0] == 0:
        raise ShapeError("q_command", f"shape (K, {arm.n}) with K >= 1", f"shape {command.shape}")
    if (q_measured is None) == (positions is None):
        raise InvalidArgumentError(
            "q_measured", "exactly one of q_measured and positions", "both or neither"
        )
    limit = as_int(iterations, "iterations", minimum=1, maximum=10_000)
    if q_measured is not None:
        measured = arm.check_q(q_measured, "q_measured")
        if measured.shape != command.shape:
            raise ShapeError("q_measured", f"shape {command.shape}", f"shape {measured.shape}")
        error = _difference(measured, command)
        with np.errstate(over="ignore", invalid="ignore"):
            offsets = error.mean(axis=0)
        if not np.isfinite(offsets).all():
            raise NonFiniteError(
                "q_measured",
                "errors from q_command whose mean is finite",
                "a mean beyond float64's range",
            )
        return OffsetEstimate(offsets, _rms(error, offsets), 1.0, 0)
    k = command.shape[0]
    points = as_float_array(positions, "positions", last=3)
    if points.shape != (k, 3):
        raise ShapeError("positions", f"shape ({k}, 3) like q_command", f"shape {points.shape}")
    if 3 * k < arm.n:
        raise InvalidArgumentError(
            "positions",
            f"at least {math.ceil(arm.n / 3)} poses for {arm.n} offsets (3 equations each)",
            f"{k}",
        )
    if np.abs(points).max() > MAX_LENGTH:
        raise InvalidArgumentError(
            "positions", f"coordinates within +-{MAX_LENGTH:g} m", describe(points)
        )
    return _gauss_newton(arm, command, points, limit)


def _gauss_newton(arm: Arm, command: FloatArray, points: FloatArray, limit: int) -> OffsetEstimate:
    # FK is 2 pi periodic in each joint: reducing huge commanded angles keeps
    # command + offsets finite and leaves ordinary ones exactly as given.
    base = np.where(np.abs(command) <= math.pi, command, _wrap(command))
    offsets = np.zeros(arm.n)
    done = 0
    condition = math.inf
    while done < limit:
        done += 1
        q = base + offsets
        residual = (points - arm.fk(q)[:, :3, 3]).reshape(-1)
        jac = arm.jacobian(q)[:, :3, :].reshape(-1, arm.n)
        step, *_ = np.linalg.lstsq(jac, residual, rcond=None)
        singular = np.linalg.svd(jac, compute_uv=False)
        condition = float(singular[0] / singular[-1]) if singular[-1] > 0 else math.inf
        offsets = _wrap(offsets + step)
        if np.abs(step).max() < 1e-14:
            break
    residual = points - arm.fk(base + offsets)[:, :3, 3]
    return OffsetEstimate(offsets, _rms(residual), max(condition, 1.0), done)
