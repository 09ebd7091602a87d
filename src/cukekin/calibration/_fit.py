"""``calibrate``: the D-H errors, tool point, instrument frame and compliances from measurements.

Levenberg-Marquardt on the column-scaled identification Jacobian over the
identifiable subset (:mod:`._select`), started from the nominal geometry and
the rigid transform that best aligns its tool points with the measured ones
(Kabsch). Standard errors come from the residual variance and (J^T J)^-1.
"""

from __future__ import annotations

import math

import numpy as np

from .._errors import CukekinError, InvalidArgumentError, NonFiniteError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import (
    MAX_LENGTH,
    as_float,
    as_float_array,
    as_int,
    as_transform,
    describe,
    rotation_tolerance,
)
from ..model._arm import Arm
from ._model import Parameters, deflected_torque, jacobian, names, rotation_vector
from ._model import positions as model_positions
from ._result import Calibration, CalibrationParameter
from ._select import DEFAULT_MAX_CONDITION, select

__all__ = ["as_flag", "calibrate", "nominal_parameters", "reduced_jacobian", "require_dh_arm"]

_BLOCK = 1024
"""Measurements per block of the Jacobian's QR (a few MB at a time)."""


def as_flag(value: object, name: str) -> bool:
    """``value`` as a bool if it is one (Python or numpy), else raise."""
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidArgumentError(name, "True or False", describe(value))
    return bool(value)


def require_dh_arm(arm: object) -> Arm:
    """``arm`` if it is an :class:`Arm` on a standard D-H table, else raise."""
    if not isinstance(arm, Arm):
        raise InvalidArgumentError(
            "arm", "an Arm on a D-H table (e.g. CucumberArm())", describe(arm)
        )
    try:
        table = arm.dh
    except CukekinError:
        raise InvalidArgumentError(
            "arm", "an Arm built from a D-H table (calibration fits its parameters)", repr(arm)
        ) from None
    if table.convention != "standard":
        raise InvalidArgumentError("arm", "a standard D-H table", f"{table.convention!r} D-H")
    return arm


def kabsch(source: FloatArray, target: FloatArray, weights: FloatArray) -> FloatArray:
    """The rigid transform T minimising sum w |T source - target|^2, ``(4, 4)``."""
    w = weights / weights.sum()
    mean_s, mean_t = w @ source, w @ target
    cov = (target - mean_t).T @ ((source - mean_s) * w[:, None])
    u, _, vt = np.linalg.svd(cov)
    sign = np.sign(np.linalg.det(u @ vt)) or 1.0
    rotation = u @ np.diag([1.0, 1.0, sign]) @ vt
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = mean_t - rotation @ mean_s
    return out


def nominal_parameters(arm: Arm, frame: FloatArray | None = None) -> Parameters:
    """The nominal model of ``arm`` seen from ``frame`` (identity if None)."""
    return Parameters.of_table(arm.dh, np.eye(4) if frame is None else frame)


def _measurements(arm: Arm, q: ArrayLike, positions_: ArrayLike) -> tuple[FloatArray, FloatArray]:
    angles = arm.check_q(q, "q")
    if angles.ndim != 2 or angles.shape[0] == 0:
        raise ShapeError(
            "q", f"shape (N, {arm.n}) with N >= 1: one row per measurement", f"{angles.shape}"
        )
    count = angles.shape[0]
    points = np.array(as_float_array(positions_, "positions", last=3, finite=False))
    if points.shape != (count, 3):
        raise ShapeError("positions", f"shape ({count}, 3) like q", f"shape {points.shape}")
    bad = ~np.isfinite(points).all(axis=1)
    if bad.any():
        rows = np.flatnonzero(bad).tolist()
        raise NonFiniteError(
            "positions",
            "finite coordinates in every row (drop the failed readings)",
            f"rows {rows}",
        )
    if np.abs(points).max() > MAX_LENGTH:
        raise InvalidArgumentError(
            "positions", f"coordinates within +-{MAX_LENGTH:g} m", describe(points)
        )
    outside = np.flatnonzero(~arm.within_limits(angles))
    if outside.size:  # the encoders cannot read them: degrees given as radians, or a bad file
        row = int(outside[0])
        joint = int(np.flatnonzero((angles[row] < arm.lower) | (angles[row] > arm.upper))[0])
        raise InvalidArgumentError(
            "q",
            "encoder angles inside the joint limits [rad] (degrees given as radians?)",
            f"{outside.size} rows outside them, e.g. row {row}: {arm.joint_names[joint]} = "
            f"{angles[row, joint]:.6g} rad, limits [{arm.lower[joint]:.6g}, "
            f"{arm.upper[joint]:.6g}]",
        )
    if np.ptp(angles, axis=0).max() <= 1e-9:
        raise InvalidArgumentError(
            "q", "measurements at several configurations", "every row the same configuration"
        )
    _check_copies(angles, points)
    return angles, points


def _check_copies(angles: FloatArray, points: FloatArray) -> None:
    """Refuse rows that repeat an earlier row exactly, angles and position alike.

    A new reading of a pose differs from the last in the instrument's noise (a
    FaroArm's 0.013 mm is hundreds of times the 0.1 um a CSV's 4 decimals keep);
    an identical row is the same reading counted twice. The standard errors take
    every row for an independent reading: 30 readings pasted 100 times made them
    10 times smaller (sqrt(100)) with nothing measured again.
    """
    rows = np.concatenate([angles, points], axis=1)
    _, first, inverse = np.unique(rows, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    copies = np.flatnonzero(first[inverse] != np.arange(rows.shape[0]))
    if copies.size:
        row = int(copies[0])
        shown = ", ".join(str(int(k)) for k in copies[:10]) + (", ..." if copies.size > 10 else "")
        raise InvalidArgumentError(
            "positions",
            "one row per reading: a row that repeats another exactly, angles and position, "
            "is the same reading counted again (it would shrink the standard errors with "
            "nothing measured again): drop the copies",
            f"{copies.size} of {rows.shape[0]} rows repeat an earlier one (rows {shown}; "
            f"row {row} is row {int(first[inverse[row]])})",
        )


def _spread(points: FloatArray) -> float:
    """RMS distance of points ``(N, 3)`` from their mean [m]."""
    return float(np.sqrt(np.mean(np.sum((points - points.mean(axis=0)) ** 2, axis=1))))


def _check_spread(model: FloatArray, measured: FloatArray) -> None:
    """Refuse positions that no rigid motion of the nominal tool points comes near.

    A rigid transform keeps the spread of the points; the real arm differs from
    the nominal by millimetres, so the spreads agree to a few percent. A factor
    of 2 apart means other units (mm given as m), one point repeated, or
    positions that belong to other joint angles.
    """
    expected, got = _spread(model), _spread(measured)
    if not expected / 2.0 <= got <= 2.0 * expected:
        ratio = got / expected if expected > 0.0 else math.inf
        if ratio > 2.0:
            hint = (
                f"{ratio:.3g} times wider: millimetres given as metres? divide by 1000, or "
                "read_measurements(length_unit='mm')"
                if 300.0 <= ratio <= 3000.0
                else f"{ratio:.3g} times wider: other units, or positions of other angles?"
            )
        else:
            hint = (
                "one point repeated, or the positions of other angles?"
                if got < 1e-9
                else f"{1.0 / ratio:.3g} times narrower: metres given as millimetres? "
                "multiply by 1000, or positions of other angles?"
            )
        raise InvalidArgumentError(
            "positions",
            f"tool positions [m] spread about their mean like the nominal model's at q "
            f"({expected * 1e3:.4g} mm RMS)",
            f"a spread of {got * 1e3:.4g} mm RMS ({hint})",
        )


def _weights(weights: ArrayLike | None, count: int) -> FloatArray:
    if weights is None:
        return np.ones(count)
    w = np.array(as_float_array(weights, "weights"))
    if w.shape != (count,):
        raise ShapeError("weights", f"shape ({count},): one per measurement", f"shape {w.shape}")
    if not (w > 0.0).all():
        raise InvalidArgumentError("weights", "weights > 0", describe(w))
    w = w / w.max()  # first: a mean of huge weights would overflow
    normalised: FloatArray = w / w.mean()
    return normalised


def calibrate(
    arm: Arm,
    q: ArrayLike,
    positions: ArrayLike,
    *,
    frame: ArrayLike | None = None,
    compliance: bool = False,
    weights: ArrayLike | None = None,
    max_condition: float = DEFAULT_MAX_CONDITION,
    max_iterations: int = 100,
) -> Calibration:
    """Identify an arm's geometry (and joint compliance) from measured tool positions.

    Fits, by Levenberg-Marquardt, every D-H parameter's error (the joint zero
    ``theta``, ``d``, ``a`` and ``alpha`` of each link), the tool point in the
    last D-H frame, the instrument's frame unless given, and with
    ``compliance`` one compliance per joint: the angle a joint deflects per
    N m of gravity torque, the torque computed by Pinocchio from the arm's URDF
    masses at the deflected configuration. Only what the data can identify is
    fitted (an SVD of the scaled identification Jacobian, see
    :attr:`Calibration.fixed`); the rest keeps its nominal value.

    Args:
        arm: The nominal arm, built on a standard D-H table (``CucumberArm()``).
        q: Joint angles as the encoders read them [rad], shape ``(N, n)``,
            inside the joint limits.
        positions: Tool positions the instrument measured, in its own frame
            [m], shape ``(N, 3)``.
        frame: ``transform_base_to_instrument`` (maps base coordinates to the
            instrument's) if known, shape ``(4, 4)``; None: identified.
        compliance: Whether to identify joint compliances.
        weights: Weight of each measurement (e.g. inverse variances), shape
            ``(N,)``, > 0; None: all equal.
        max_condition: Largest condition number of the identified set (> 1, at
            most 1e8: beyond, float64 cannot tell a redundant parameter from a
            poorly observed one).
        max_iterations: Levenberg-Marquardt iterations at most (1 to 10000).

    Returns:
        A :class:`Calibration`.

    Raises:
        InvalidArgumentError: ``arm`` is not a standard D-H arm; too few
            measurements for the parameters; every measurement at one
            configuration; angles outside the joint limits (degrees given as
            radians?); positions whose spread is not the nominal model's (mm
            given as m, one point repeated); rows that repeat an earlier row
            exactly, angles and position (a reading pasted twice: it would
            shrink the standard errors); a frame translation beyond
            +-1e6 m; bad weights or options; or configurations too alike to
            locate the tool and the instrument frame (an ill-conditioned set;
            ``max_condition`` is named when the default limit would do).
        ShapeError: ``q``, ``positions``, ``weights`` or ``frame`` have the
            wrong shape.
        NonFiniteError: NaN or infinite angles, or positions with NaN rows
            (the message lists them).
    """
    arm = require_dh_arm(arm)
    compliance = as_flag(compliance, "compliance")
    q_enc, measured = _measurements(arm, q, positions)
    w = _weights(weights, q_enc.shape[0])
    limit = as_float(max_condition, "max_condition", minimum=1.0 + 1e-9, maximum=1e8)
    iterations = as_int(max_iterations, "max_iterations", minimum=1, maximum=10_000)
    known = None if frame is None else as_transform(frame, "frame")
    if known is not None and np.abs(known[:3, 3]).max() > MAX_LENGTH:
        raise InvalidArgumentError(
            "frame", f"a translation within +-{MAX_LENGTH:g} m", repr(known[:3, 3].tolist())
        )
    rotation = None if known is None else known[:3, :3]
    if rotation is not None and not (  # a float32 rotation passes: orthonormalize it
        np.abs(rotation @ rotation.T - np.eye(3)).max() <= rotation_tolerance(np.float64)
    ):
        u, _, vt = np.linalg.svd(rotation)
        known = np.array(known)
        known[:3, :3] = u @ vt
    n = arm.n
    all_names = names(n)
    order = [] if known is not None else list(range(6))
    order += list(range(6 + 4 * n, 6 + 4 * n + 3)) + list(range(6, 6 + 4 * n))
    if compliance:
        order += list(range(6 + 4 * n + 3, 6 + 5 * n + 3))
    count = q_enc.shape[0]
    needed = math.ceil(len(order) / 3) + 1
    if count < needed:
        raise InvalidArgumentError(
            "positions",
            f"at least {needed} measurements for {len(order)} candidate parameters "
            "(3 coordinates each, and some to spare)",
            f"{count}",
        )
    base = arm.dh.transform_dh0_to_base
    nominal = nominal_parameters(arm)
    rigid = np.zeros_like(q_enc)
    nominal_points = model_positions(nominal, base, q_enc, rigid)
    _check_spread(nominal_points, measured)
    start = kabsch(nominal_points, measured, w) if known is None else known
    initial = nominal_parameters(arm, start)
    root_w = np.sqrt(w)[:, None]
    loaded = _torque(arm, initial, q_enc, compliance)  # the compliance columns need the torques
    matrix = reduced_jacobian(initial, base, q_enc, loaded, root_w)
    selection = select(matrix, order, limit)
    core = [j for j in order[: (0 if known is not None else 6) + 3] if j in selection.fixed]
    if core and limit < DEFAULT_MAX_CONDITION:
        default = select(matrix, order, DEFAULT_MAX_CONDITION).fixed
        if not any(j in default for j in core):  # the caller's tighter limit is the cause
            raise InvalidArgumentError(
                "max_condition",
                f"a limit that leaves the tool and the instrument frame identifiable from "
                f"these configurations (the default {DEFAULT_MAX_CONDITION:g} does)",
                f"{limit:g}: {', '.join(all_names[j] for j in core)} not identifiable",
            )
    if core:
        raise InvalidArgumentError(
            "q",
            f"configurations varied enough to locate the tool and the instrument frame "
            f"(condition <= {limit:g})",
            f"an ill-conditioned set: {', '.join(all_names[j] for j in core)} not identifiable",
        )
    fitted, done = _levenberg_marquardt(
        arm, initial, q_enc, measured, root_w, selection.kept, compliance, iterations
    )
    torque = _torque(arm, fitted, q_enc, compliance)
    residuals = measured - model_positions(fitted, base, q_enc, torque)
    jac = reduced_jacobian(fitted, base, q_enc, torque, root_w)
    kept = list(selection.kept)
    dof = 3 * count - len(kept)
    sigma2 = float(((residuals * root_w) ** 2).sum()) / dof if dof > 0 else 0.0
    errors = _standard_errors(jac[:, kept], sigma2)
    before = measured - model_positions(initial, base, q_enc, rigid)
    return Calibration(
        nominal=arm,
        table=fitted.table(arm.dh),
        transform_base_to_instrument=fitted.frame,
        compliance=fitted.compliance,
        parameters=_parameter_rows(fitted, initial, kept, errors, all_names, order),
        q=q_enc,
        positions=measured,
        residuals=residuals,
        residuals_nominal=before,
        condition=selection.condition,
        rank=selection.rank,
        iterations=done,
        compliant=compliance,
    )


def _torque(arm: Arm, params: Parameters, q: FloatArray, compliance: bool) -> FloatArray:
    if not compliance:
        return np.zeros_like(q)
    return deflected_torque(arm, params, q)


def _levenberg_marquardt(
    arm: Arm,
    params: Parameters,
    q: FloatArray,
    measured: FloatArray,
    root_w: FloatArray,
    kept: tuple[int, ...],
    compliance: bool,
    limit: int,
) -> tuple[Parameters, int]:
    base = arm.dh.transform_dh0_to_base
    columns = list(kept)
    size = 6 + 5 * arm.n + 3
    torque = _torque(arm, params, q, compliance)
    residual = (measured - model_positions(params, base, q, torque)) * root_w
    cost = float((residual**2).sum())
    damping = 1e-3
    done = 0
    reduced: FloatArray | None = None
    while done < limit:
        done += 1
        if reduced is None:  # |J s - r| = |R s - z| up to a constant: the QR of [J r]
            reduced = reduced_jacobian(params, base, q, torque, root_w, columns, residual)
        k = len(columns)
        jac, projected = reduced[:, :k], reduced[:, k]
        norms = np.linalg.norm(jac, axis=0)
        scaled = jac / norms
        augmented = np.vstack([scaled, math.sqrt(damping) * np.eye(k)])
        rhs = np.concatenate([projected, np.zeros(k)])
        step_scaled, *_ = np.linalg.lstsq(augmented, rhs, rcond=None)
        step = np.zeros(size)
        step[columns] = step_scaled / norms
        trial = params.stepped(step)
        trial_torque = _torque(arm, trial, q, compliance)
        trial_residual = (measured - model_positions(trial, base, q, trial_torque)) * root_w
        trial_cost = float((trial_residual**2).sum())
        if trial_cost <= cost:
            small = cost - trial_cost <= 1e-14 * cost or float(np.abs(step_scaled).max()) < 1e-12
            params, torque, residual, cost = trial, trial_torque, trial_residual, trial_cost
            reduced = None
            damping = max(damping / 10.0, 1e-12)
            if small:
                break
        else:
            damping *= 10.0
            if damping > 1e12 or trial_cost - cost <= 1e-14 * cost:  # at rounding's floor
                break
    return params, done


def reduced_jacobian(
    params: Parameters,
    base: FloatArray,
    q: FloatArray,
    torque: FloatArray,
    root_w: FloatArray,
    columns: list[int] | None = None,
    residual: FloatArray | None = None,
) -> FloatArray:
    """R of the QR of the weighted Jacobian (``columns`` of it, then ``residual``), ``(<= p, p)``.

    Built block by block (a tall-skinny QR), so a large file's Jacobian never
    sits in memory whole: R has J's column norms and Gram matrix, hence every
    column subset's singular values, condition number and (J^T J)^-1; with the
    weighted residual ``(N, 3)`` as a last column, its last column holds Q^T r.
    """
    out: FloatArray = np.zeros((0, 0))
    for start in range(0, q.shape[0], _BLOCK):
        rows = slice(start, start + _BLOCK)
        jac = jacobian(params, base, q[rows], torque[rows]) * root_w[rows, :, None]
        block = jac.reshape(jac.shape[0] * 3, -1)
        if columns is not None:
            block = block[:, columns]
        if residual is not None:
            block = np.hstack([block, residual[rows].reshape(-1, 1)])
        stacked = np.vstack([out, block]) if out.size else block
        out = np.asarray(np.linalg.qr(stacked, mode="r"), dtype=np.float64)
    return out


def _standard_errors(jac: FloatArray, sigma2: float) -> FloatArray:
    """sqrt(diag(sigma^2 (J^T J)^-1)) through the SVD of the column-scaled J."""
    if jac.shape[1] == 0:
        return np.zeros(0)
    norms = np.linalg.norm(jac, axis=0)
    _, singular, vt = np.linalg.svd(jac / norms, full_matrices=False)
    inverse = (vt.T / singular**2) @ vt
    errors: FloatArray = np.sqrt(sigma2 * np.diag(inverse)) / norms
    return errors


def _parameter_rows(
    fitted: Parameters,
    initial: Parameters,
    kept: list[int],
    errors: FloatArray,
    all_names: tuple[str, ...],
    order: list[int],
) -> tuple[CalibrationParameter, ...]:
    frame_value = np.concatenate([fitted.frame[:3, 3], rotation_vector(fitted.frame[:3, :3])])
    frame_start = np.concatenate([initial.frame[:3, 3], rotation_vector(initial.frame[:3, :3])])
    values = np.concatenate([frame_value, fitted.vector()])
    starts = np.concatenate([frame_start, initial.vector()])
    error_of = dict(zip(kept, errors.tolist(), strict=True))
    rows = []
    shown = set(order) | set(range(6 + 4 * fitted.n + 3))  # the frame even when given
    for j, name in enumerate(all_names):
        if j not in shown:
            continue
        rows.append(
            CalibrationParameter(
                name=name,
                value=float(values[j]),
                nominal=float(starts[j]),
                standard_error=error_of.get(j, 0.0),
                identified=j in error_of,
            )
        )
    return tuple(rows)
