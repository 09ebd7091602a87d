"""Cycloidal joint trajectories (the paper's Eqs. (14)-(19)), batched.

With normalised time tau = (t - t0) / T clipped to [0, 1]::

    s(tau)   = tau - sin(2 pi tau) / (2 pi)
    s'(tau)  = 1 - cos(2 pi tau)
    s''(tau) = 2 pi sin(2 pi tau)
    q   = q0 + (qf - q0) s,   dq = (qf - q0) / T s',   ddq = (qf - q0) / T^2 s''

Layout: the sine and cosine depend on (move, sample) only, so they are taken
once per sample, not per joint; the outputs are filled joint-major, each
joint's time series contiguous, so every ufunc's inner loop runs over the long
time axis instead of the 4 joints. ``Trajectory.q`` is therefore a view of
shape ``(..., N, J)`` whose memory order is ``(..., J, N)``. Work is done in
cache-sized chunks of moves, spread over the cores. (Storing ``(J, N, B)``, so
the inner loops run over the moves, measured slower on fresh memory.)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._parallel import for_each_chunk
from .._typing import FloatArray
from .._validate import as_float, as_float_array, check_finite, describe
from ._clock import CAN_PERIOD, MAX_CLOCK_SAMPLES, controller_clock
from ._trajectory import Trajectory

__all__ = [
    "cycloidal",
    "min_duration",
    "sampled_cycloidal",
]

_TWO_PI = 2.0 * math.pi
_SAMPLES_PER_CHUNK = 8192  # (move, sample) pairs per chunk: ~1 MB of work in L2


def _batch_values(value: Any, name: str, positive: bool) -> FloatArray:
    array = as_float_array(value, name)
    if array.ndim > 1:
        raise ShapeError(name, "a scalar or shape (B,)", f"shape {array.shape}")
    if positive and not (array > 0.0).all():
        bad = array.reshape(-1)[np.argmax(~(array.reshape(-1) > 0.0))]
        raise InvalidArgumentError(name, "durations > 0 [s]", repr(float(bad)))
    return array


def _profile(
    times: FloatArray, t0: FloatArray, duration: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """s, s'/2 and s''/(4 pi) on the broadcast of ``times`` against the moves.

    With h = tan(pi tau): sin(2 pi tau) = 2h / (1 + h^2) and
    1 - cos(2 pi tau) = 2h^2 / (1 + h^2); the factors 2 and 4 pi are folded into
    the per-move scales by the caller.
    """
    tau = np.subtract(times, t0)
    np.divide(tau, duration, out=tau)  # T / T is 1; T * (1 / T) need not be
    np.clip(tau, 0.0, 1.0, out=tau)
    # tan has period pi: tan(pi tau) = tan(pi (tau - rint(tau))). The shift is
    # exact and makes the end exact: tan(pi * 0) is 0, tan(pi) is -1.2e-16.
    h = np.rint(tau)
    np.subtract(tau, h, out=h)
    np.multiply(h, math.pi, out=h)
    np.tan(h, out=h)
    h2 = np.multiply(h, h)
    d = np.add(h2, 1.0)
    np.reciprocal(d, out=d)
    np.multiply(h, d, out=h)  # sin(2 pi tau) / 2
    np.multiply(h2, d, out=h2)  # (1 - cos(2 pi tau)) / 2
    s = np.multiply(h, -1.0 / math.pi, out=d)
    np.add(s, tau, out=s)  # Eq. (14): tau - sin(2 pi tau) / (2 pi); 0 before, 1 after
    return s, h2, h


def _exact_step(
    q0: FloatArray, qf: FloatArray, delta: FloatArray
) -> tuple[FloatArray, list[tuple[int, int]]]:
    """A step with ``q0 + step == qf`` exactly, so moves end on the goal.

    ``q0 + (qf - q0)`` can miss ``qf`` by an ulp; one correction by the rounding
    error nearly always lands it. The (move, joint) pairs it does not land are
    returned for an explicit fix.
    """
    step = delta.copy()
    miss = (q0 + step) - qf
    step -= miss
    wrong = np.argwhere((q0 + step) != qf)
    return step, [(int(b), int(j)) for b, j in wrong]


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
        t: Sample times [s], shape ``(N,)``, any order.
        t0: Start time of the moves [s], a scalar or shape ``(B,)``.
        dtype: ``numpy.float64`` (default) or ``numpy.float32`` outputs, the
            latter to halve the memory of very large batches.

    Returns:
        A :class:`Trajectory` with ``q``, ``dq``, ``ddq`` of shape ``(N, J)``
        (no batch axis anywhere) or ``(B, N, J)``.

    Raises:
        ShapeError: shapes that do not broadcast, or ``t`` not 1-D.
        NonFiniteError: NaN or infinite angles, durations or times.
        InvalidArgumentError: a duration <= 0, non-numeric input, a bad dtype.
    """
    if dtype not in (np.float64, np.float32):
        raise InvalidArgumentError("dtype", "numpy.float64 or numpy.float32", describe(dtype))
    start = as_float_array(q0, "q0")
    goal = as_float_array(qf, "qf")
    for name, array in (("q0", start), ("qf", goal)):
        if array.ndim not in (1, 2) or array.shape[-1] == 0:
            raise ShapeError(name, "shape (J,) or (B, J)", f"shape {array.shape}")
    times = as_float_array(t, "t")
    if times.ndim != 1:
        raise ShapeError("t", "shape (N,)", f"shape {times.shape}")
    durations = _batch_values(duration, "duration", positive=True)
    starts = _batch_values(t0, "t0", positive=False)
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
    q0_b = np.broadcast_to(start, (b, j))
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is refused just below
        delta = np.broadcast_to(goal, (b, j)) - q0_b
        t_b = np.broadcast_to(durations, (b,))
        inv_t = 1.0 / t_b
        vel_scale = delta * inv_t[:, None]
        acc_scale = vel_scale * inv_t[:, None]
    check_finite(delta, "qf")
    if not (np.isfinite(vel_scale).all() and np.isfinite(acc_scale).all()):
        raise InvalidArgumentError("duration", "durations long enough for finite rates", "overflow")
    t0_b = np.broadcast_to(starts, (b,))
    goal_b = np.broadcast_to(goal, (b, j))
    step, inexact = _exact_step(q0_b, goal_b, delta)
    # With h = tan(pi tau) (the half-angle form; numpy's SIMD tan is several times faster
    # than its sin and cos here, and 1 - cos(2 pi tau) = 2 h^2 / (1 + h^2) has no
    # cancellation near the ends):
    #   sin(2 pi tau) = 2 h / (1 + h^2),  1 - cos(2 pi tau) = 2 h^2 / (1 + h^2).
    vel_scale = vel_scale * 2.0  # s' = 2 h^2 / (1 + h^2)
    acc_scale = acc_scale * (2.0 * _TWO_PI)  # s'' = 2 pi * 2 h / (1 + h^2)
    kw: dict[str, Any] = {"casting": "same_kind"}
    # Joint-major storage (B, J, N): the inner loops run over the samples.
    out = [np.empty((b, j, n), dtype=dtype) for _ in range(3)]
    per_chunk = max(1, _SAMPLES_PER_CHUNK // max(n, 1))

    def kernel(lo: int, hi: int) -> None:
        s, ds, dds = _profile(times[None, :], t0_b[lo:hi, None], t_b[lo:hi, None])
        q = out[0][lo:hi]
        np.multiply(step[lo:hi, :, None], s[:, None, :], out=q, **kw)  # Eq. (17)
        np.add(q, q0_b[lo:hi, :, None], out=q, **kw)
        np.multiply(vel_scale[lo:hi, :, None], ds[:, None, :], out=out[1][lo:hi], **kw)  # (18)
        np.multiply(acc_scale[lo:hi, :, None], dds[:, None, :], out=out[2][lo:hi], **kw)  # (19)

    for_each_chunk(b, kernel, chunk=per_chunk, thread_chunk=4 * per_chunk)
    views = [a.transpose(0, 2, 1) for a in out]
    for move, joint in inexact:  # rare: no step lands exactly on qf
        views[0][move, (times - t0_b[move]) >= t_b[move], joint] = goal_b[move, joint]
    if not batched:
        views = [v[0] for v in views]
    return Trajectory(times, views[0], views[1], views[2])


def min_duration(q0: Any, qf: Any, vmax: Any, amax: Any) -> FloatArray:
    """Shortest common duration of cycloidal moves within joint limits.

    A cycloid over delta in time T peaks at velocity 2 |delta| / T (tau = 1/2)
    and at acceleration 2 pi |delta| / T^2 (tau = 1/4), so each joint needs
    T >= max(2 |delta| / vmax, sqrt(2 pi |delta| / amax)); all joints share the
    largest, so they start and stop together.

    Args:
        q0: Start angles [rad], shape ``(J,)`` or ``(B, J)``.
        qf: Goal angles [rad], broadcastable with ``q0``.
        vmax: Velocity limits [rad/s] > 0, a scalar or shape ``(J,)``.
        amax: Acceleration limits [rad/s^2] > 0, a scalar or shape ``(J,)``.

    Returns:
        Durations [s], shape ``()`` or ``(B,)``; 0 for a standstill.

    Raises:
        InvalidArgumentError: a limit <= 0; ShapeError or NonFiniteError for
            bad angles.
    """
    start = as_float_array(q0, "q0")
    goal = as_float_array(qf, "qf")
    try:
        delta = np.abs(np.broadcast_to(goal, np.broadcast_shapes(start.shape, goal.shape)) - start)
    except ValueError:
        raise ShapeError(
            "qf", f"a shape broadcastable with q0 {start.shape}", f"shape {goal.shape}"
        ) from None
    if delta.ndim not in (1, 2):
        raise ShapeError("q0", "shape (J,) or (B, J)", f"shape {delta.shape}")
    limits = []
    for name, value in (("vmax", vmax), ("amax", amax)):
        array = as_float_array(value, name)
        if array.ndim > 1 or (array.ndim == 1 and array.shape[0] != delta.shape[-1]):
            raise ShapeError(
                name, f"a scalar or shape ({delta.shape[-1]},)", f"shape {array.shape}"
            )
        if not (array > 0.0).all():
            raise InvalidArgumentError(name, "limits > 0", repr(array.tolist()))
        limits.append(array)
    needed = np.maximum(2.0 * delta / limits[0], np.sqrt(_TWO_PI * delta / limits[1]))
    return np.asarray(needed.max(axis=-1))


def sampled_cycloidal(
    q0: Any,
    qf: Any,
    duration: Any,
    period: float = CAN_PERIOD,
    *,
    round_up: bool = True,
    dtype: type[np.floating[Any]] = np.float64,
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

    Returns:
        A :class:`Trajectory` from t = 0 to the longest move's end, both
        included; shorter moves hold their goal.
    """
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
        ticks = np.ceil(durations / period - 1e-9 * np.maximum(1.0, durations / period))
        durations = ticks * period
    times, _ = controller_clock(float(durations.max()), period, round_up=round_up)
    return cycloidal(q0, qf, durations, times, dtype=dtype)
