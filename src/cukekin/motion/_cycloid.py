"""Cycloidal joint trajectories (the paper's Eqs. (14)-(19)), batched.

With normalised time tau = (t - t0) / T clipped to [0, 1]::

    s(tau)   = tau - sin(2 pi tau) / (2 pi)
    s'(tau)  = 1 - cos(2 pi tau)
    s''(tau) = 2 pi sin(2 pi tau)
    q   = q0 + (qf - q0) s,   dq = (qf - q0) / T s',   ddq = (qf - q0) / T^2 s''

Layout: the sine and cosine depend on (move, sample) only, so they are taken
once per sample, not per joint; the outputs are filled joint-major, each
joint's time series contiguous, so the kernel's inner loops run over the long
time axis instead of the 4 joints. ``Trajectory.q`` is therefore a view of
shape ``(..., N, J)`` whose memory order is ``(..., J, N)``. The sampling is
compiled (src/core/motion/cycloid.cpp, via ``cukekin._core.kin``): blocks of
256 samples of one move, spread over the cores; this module validates and
computes the per-move scales. The numpy generator it replaced is the tests'
oracle (tests/reference_cycloid.py).

Accepted input gives finite output: a move whose peak velocity 2 |qf - q0| / T
or peak acceleration 2 pi |qf - q0| / T^2 does not fit the output dtype is
refused with an InvalidArgumentError that shows the caller's values.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._core.kin import cycloid as cycloid_kernel
from .._errors import InvalidArgumentError, NonFiniteError, ShapeError
from .._typing import BoolArray, FloatArray
from .._validate import as_float, as_float_array, describe, frozen, frozen_copy
from ..model import Arm
from ._clock import CAN_PERIOD, MAX_CLOCK_SAMPLES, controller_clock, whole_ticks
from ._trajectory import Trajectory, check_increasing

__all__ = [
    "cycloidal",
    "min_duration",
    "sampled_cycloidal",
]

_TWO_PI = 2.0 * math.pi


def _batch_values(value: Any, name: str, positive: bool) -> FloatArray:
    array = as_float_array(value, name)
    if array.ndim > 1:
        raise ShapeError(name, "a scalar or shape (B,)", f"shape {array.shape}")
    if positive and not (array > 0.0).all():
        bad = array.reshape(-1)[np.argmax(~(array.reshape(-1) > 0.0))]
        raise InvalidArgumentError(name, "durations > 0 [s]", repr(float(bad)))
    return array


def _rows(array: FloatArray, shape: tuple[int, ...]) -> FloatArray:
    """``array`` broadcast to ``shape``, C-contiguous (itself when it already is)."""
    if array.shape == shape and array.flags.c_contiguous:
        return array
    if array.ndim == 0:
        return np.full(shape, float(array))
    if array.size == math.prod(shape):  # (J,) as (1, J): the same values
        return np.ascontiguousarray(array.reshape(shape))
    return np.ascontiguousarray(np.broadcast_to(array, shape))


def _exact_step(q0: FloatArray, qf: FloatArray, delta: FloatArray) -> FloatArray:
    """A step with ``q0 + step == qf`` where one correction lands it.

    ``q0 + (qf - q0)`` can miss ``qf`` by an ulp; one correction by the rounding
    error nearly always lands it, so the samples just before the end approach
    ``qf`` itself. (The end is exact regardless: the kernel writes ``qf`` once
    tau = 1, and ``(t - t0) / T >= 1`` whenever ``t - t0 >= T``.)
    """
    step = delta.copy()
    with np.errstate(over="ignore", invalid="ignore"):  # near the float range: left as is
        miss = (q0 + step) - qf
        fixed = step - miss
    return np.where(np.isfinite(fixed), fixed, step)


def cycloidal(
    q0: Any,
    qf: Any,
    duration: Any,
    t: Any,
    *,
    t0: Any = 0.0,
    dtype: type[np.floating[Any]] = np.float64,
) -> Trajectory:
    """Cycloidal moves from ``q0`` to ``qf``, sampled at times ``t``.

    Samples at ``t <= t0`` hold ``q0`` and at ``t - t0 >= duration`` hold
    ``qf``, exactly, with zero velocity and acceleration. ``q0 == qf`` is a clean
    standstill.

    Args:
        q0: Start angles [rad], shape ``(J,)`` or ``(B, J)``.
        qf: Goal angles [rad], broadcastable with ``q0``.
        duration: Move duration T [s] > 0, a scalar or shape ``(B,)``.
        t: Sample times [s], shape ``(N,)``, strictly increasing.
        t0: Start time of the moves [s], a scalar or shape ``(B,)``.
        dtype: ``numpy.float64`` (default) or ``numpy.float32`` outputs, the
            latter to halve the memory of very large batches.

    Returns:
        A :class:`Trajectory` with ``q``, ``dq``, ``ddq`` of shape ``(N, J)``
        (no batch axis anywhere) or ``(B, N, J)``.

    Raises:
        ShapeError: shapes that do not broadcast, or ``t`` not 1-D.
        NonFiniteError: NaN or infinite angles, durations or times.
        InvalidArgumentError: a duration <= 0, non-numeric input, a bad dtype,
            times that do not increase.
    """
    return _cycloidal(q0, qf, duration, t, t0, dtype, ())


def _check_dtype(dtype: Any) -> None:
    # `in` compares with ==, which a 0-d array answers elementwise: types only.
    if not (isinstance(dtype, (type, np.dtype)) and dtype in (np.float64, np.float32)):
        raise InvalidArgumentError("dtype", "numpy.float64 or numpy.float32", describe(dtype))


def _cycloidal(
    q0: Any,
    qf: Any,
    duration: Any,
    t: Any,
    t0: Any,
    dtype: Any,
    joint_names: tuple[str, ...],
) -> Trajectory:
    _check_dtype(dtype)
    start = as_float_array(q0, "q0")
    goal = as_float_array(qf, "qf")
    for name, array in (("q0", start), ("qf", goal)):
        if array.ndim not in (1, 2) or array.shape[-1] == 0 or array.shape[0] == 0:
            raise ShapeError(name, "shape (J,) or (B, J), B and J >= 1", f"shape {array.shape}")
    times = as_float_array(t, "t")
    if times.ndim != 1:
        raise ShapeError("t", "shape (N,)", f"shape {times.shape}")
    check_increasing(times)
    durations = _batch_values(duration, "duration", positive=True)
    starts = _batch_values(t0, "t0", positive=False)
    for name, array in (("duration", durations), ("t0", starts)):
        if array.size == 0:
            raise ShapeError(name, "a scalar or shape (B,), B >= 1", f"shape {array.shape}")
    try:
        joints = np.broadcast_shapes(start.shape, goal.shape)
        moves = np.broadcast_shapes(joints[:-1], durations.shape, starts.shape)
    except ValueError:
        raise ShapeError(
            "qf",
            "q0, qf of shape (J,) or (B, J), duration and t0 scalars or (B,), all broadcastable",
            f"q0 {start.shape}, qf {goal.shape}, duration {durations.shape}, t0 {starts.shape}",
        ) from None
    batched = len(moves) == 1
    b = moves[0] if batched else 1
    j = joints[-1]
    n = times.shape[0]
    q0_b = _rows(start, (b, j))
    goal_b = _rows(goal, (b, j))
    t_b = _rows(durations, (b,))
    t0_b = _rows(starts, (b,))
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is refused just below
        delta = goal_b - q0_b
        rate = delta / t_b[:, None]  # dq = rate s', s' <= 2
        accel = rate / t_b[:, None]  # ddq = accel s'', |s''| <= 2 pi
        peaks = (np.abs(q0_b), np.abs(goal_b), 2.0 * np.abs(rate), _TWO_PI * np.abs(accel))
    _check_range(delta, peaks, float(np.finfo(dtype).max), (q0_b, goal_b, t_b), dtype)
    step = _exact_step(q0_b, goal_b, delta)
    # Joint-major storage (B, J, N): the inner loops run over the samples.
    out = [np.empty((b, j, n), dtype=dtype) for _ in range(3)]
    times_c = np.ascontiguousarray(times)
    cycloid_kernel(times_c, t0_b, t_b, q0_b, step, goal_b, rate, accel, *out)  # (14)-(19)
    # Sealed: the trajectory keeps them, uncopied.
    views = [frozen(a).transpose(0, 2, 1) for a in out]
    if not batched:
        views = [v[0] for v in views]
    # The caller's buffer may change: a sealed copy (checked finite above).
    return Trajectory._sampled(frozen_copy(times), views[0], views[1], views[2], joint_names)


def _check_range(
    delta: FloatArray,
    peaks: tuple[FloatArray, ...],
    largest: float,
    given: tuple[FloatArray, FloatArray, FloatArray],
    dtype: Any,
) -> None:
    """Refuse moves whose angles, peak rates or accelerations do not fit ``dtype``.

    Args:
        delta: qf - q0 [rad], shape ``(B, J)``.
        peaks: |q0|, |qf|, the peak velocities and accelerations, each ``(B, J)``.
        largest: The output dtype's largest finite value.
        given: The caller's q0, qf ``(B, J)`` and durations ``(B,)``, broadcast.
        dtype: The output dtype.
    """

    def got(bad: BoolArray) -> str:
        move, joint = (int(v) for v in np.argwhere(bad)[0])
        q0, qf, duration = given[0][move, joint], given[1][move, joint], given[2][move]
        where = f" (move {move}, joint {joint})" if bad.size > 1 else ""
        return f"q0={float(q0)!r}, qf={float(qf)!r}, duration={float(duration)!r}{where}"

    if not np.isfinite(delta).all():
        raise NonFiniteError("qf", "a move qf - q0 within float64 range", got(~np.isfinite(delta)))
    if all(float(peak.max()) <= largest for peak in peaks):  # the common case: one pass each
        return
    name = np.dtype(dtype).name
    checks = (
        ("q0", f"start angles within {name} range (|q0| <= {largest:.4g} rad)"),
        ("qf", f"goal angles within {name} range (|qf| <= {largest:.4g} rad)"),
        ("qf", f"a peak velocity 2 |qf - q0| / duration within {name} range ({largest:.4g})"),
        (
            "qf",
            f"a peak acceleration 2 pi |qf - q0| / duration^2 within {name} range "
            f"({largest:.4g}); give a longer duration",
        ),
    )
    for (argument, expected), peak in zip(checks, peaks, strict=True):
        inside = peak <= largest
        if not inside.all():
            raise InvalidArgumentError(argument, expected, got(~inside))


def min_duration(q0: Any, qf: Any, vmax: Any, amax: Any) -> FloatArray:
    """Shortest common duration of cycloidal moves within joint limits.

    A cycloid over delta in time T peaks at velocity 2 |delta| / T (tau = 1/2)
    and at acceleration 2 pi |delta| / T^2 (tau = 1/4), so each joint needs
    T >= max(2 |delta| / vmax, sqrt(2 pi |delta| / amax)); all joints share the
    largest, so they start and stop together.

    Args:
        q0: Start angles [rad], shape ``(J,)`` or ``(B, J)``.
        qf: Goal angles [rad], broadcastable with ``q0``.
        vmax: Velocity limits [rad/s] > 0, a scalar or shape ``(J,)``; inf
            for none.
        amax: Acceleration limits [rad/s^2] > 0, a scalar or shape ``(J,)``;
            inf for none.

    Returns:
        Durations [s], shape ``()`` or ``(B,)``; 0 for a standstill (and for
        a joint without either limit).

    Raises:
        InvalidArgumentError: a limit <= 0, or a duration beyond float64's
            range; ShapeError or NonFiniteError for bad angles.
    """
    start = as_float_array(q0, "q0")
    goal = as_float_array(qf, "qf")
    try:
        delta = np.abs(np.broadcast_to(goal, np.broadcast_shapes(start.shape, goal.shape)) - start)
    except ValueError:
        raise ShapeError(
            "qf", f"a shape broadcastable with q0 {start.shape}", f"shape {goal.shape}"
        ) from None
    if delta.ndim not in (1, 2) or delta.shape[-1] == 0:
        raise ShapeError("q0", "shape (J,) or (B, J) with J >= 1", f"shape {delta.shape}")
    limits = []
    for name, value in (("vmax", vmax), ("amax", amax)):
        array = as_float_array(value, name, finite=False)  # inf: no limit
        if array.ndim > 1 or (array.ndim == 1 and array.shape[0] != delta.shape[-1]):
            raise ShapeError(
                name, f"a scalar or shape ({delta.shape[-1]},)", f"shape {array.shape}"
            )
        if np.isnan(array).any():
            raise NonFiniteError(name, "limits > 0, inf for none (not NaN)", repr(array.tolist()))
        if not (array > 0.0).all():
            raise InvalidArgumentError(name, "limits > 0 (inf for none)", repr(array.tolist()))
        limits.append(array)
    with np.errstate(over="ignore", invalid="ignore"):
        needed = np.maximum(2.0 * delta / limits[0], np.sqrt(_TWO_PI * delta / limits[1]))
    if not np.isfinite(needed).all():
        raise InvalidArgumentError(
            "qf",
            "a move |qf - q0| and limits vmax, amax whose duration is within float64's range",
            f"|qf - q0| up to {float(delta.max())!r} rad, vmax down to "
            f"{float(limits[0].min())!r}, amax down to {float(limits[1].min())!r}",
        )
    return np.asarray(needed.max(axis=-1))


def sampled_cycloidal(
    q0: Any,
    qf: Any,
    duration: Any,
    period: float = CAN_PERIOD,
    *,
    round_up: bool = True,
    dtype: type[np.floating[Any]] = np.float64,
    arm: Any = None,
) -> Trajectory:
    """Cycloidal moves sampled on a controller clock (default 10 ms).

    Args:
        q0: Start angles [rad], shape ``(J,)`` or ``(B, J)``.
        qf: Goal angles [rad], broadcastable with ``q0``.
        duration: Durations [s] > 0, a scalar or ``(B,)``; with ``round_up``
            each is stretched to whole periods, so every move ends on a tick.
        period: Clock period [s].
        round_up: See :func:`controller_clock`.
        dtype: Output dtype, as in :func:`cycloidal`.
        arm: The arm the moves are for (a :class:`cukekin.Arm`): the joints
            are named after its ``joint_names``; None for ``joint1`` ...

    Returns:
        A :class:`Trajectory` from t = 0 to the longest move's end, both
        included; shorter moves hold their goal.

    Raises:
        InvalidArgumentError: as :func:`cycloidal`; an ``arm`` that is not an
            Arm, or of another joint count than ``q0``.
    """
    names = _arm_names(arm, q0)
    _check_dtype(dtype)
    if not isinstance(round_up, (bool, np.bool_)):
        raise InvalidArgumentError("round_up", "True or False", describe(round_up))
    durations = _batch_values(duration, "duration", positive=True)
    period = as_float(period, "period", positive=True)
    if durations.size and not durations.max() < MAX_CLOCK_SAMPLES * period:
        raise InvalidArgumentError(
            "duration",
            f"at most {MAX_CLOCK_SAMPLES} periods of {period!r} s (check the units)",
            f"{float(durations.max())!r} s",
        )
    if durations.size == 0:
        raise InvalidArgumentError("duration", "at least one duration", "an empty array")
    if round_up:
        # Whole periods, at least one: a duration shorter than a period becomes one.
        ticks = np.maximum(whole_ticks(durations, period), 1.0)
        durations = ticks * period
    times, _ = controller_clock(float(durations.max()), period, round_up=round_up)
    return _cycloidal(q0, qf, durations, times, 0.0, dtype, names)


def _arm_names(arm: Any, q0: Any) -> tuple[str, ...]:
    """The arm's joint names (checked against q0's joint count), or () for none."""
    if arm is None:
        return ()
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm or None", describe(arm))
    start = as_float_array(q0, "q0")
    joints = start.shape[-1] if start.ndim else None
    if joints != arm.n:
        raise InvalidArgumentError(
            "arm", f"an arm of as many joints as q0 ({joints})", f"{arm.n} joints"
        )
    return arm.joint_names
