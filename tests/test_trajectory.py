"""Cycloidal trajectories: the paper's law, rest to the last bit, batch == single."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cukekin as ck
from tests.reference_cycloid import reference_cycloidal

ANGLES = hnp.arrays(np.float64, 4, elements=st.floats(-3.0, 3.0))
DURATION = st.floats(0.05, 20.0)


def _paper(
    q0: np.ndarray, qf: np.ndarray, T: float, t: np.ndarray, t0: float = 0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    tau = np.clip((t - t0) / T, 0.0, 1.0)[:, None]
    d = qf - q0
    s = tau - np.sin(2 * np.pi * tau) / (2 * np.pi)
    return (
        q0 + d * s,
        d / T * (1 - np.cos(2 * np.pi * tau)),
        d / T**2 * 2 * np.pi * np.sin(2 * np.pi * tau),
    )


@given(ANGLES, ANGLES, DURATION, st.floats(-5.0, 5.0))
def test_the_papers_equations(q0: np.ndarray, qf: np.ndarray, T: float, t0: float) -> None:
    t = np.linspace(t0 - 1.0, t0 + T + 1.0, 101)
    traj = ck.cycloidal(q0, qf, T, t, t0=t0)
    q, dq, ddq = _paper(q0, qf, T, t, t0)
    scale = np.abs(qf - q0).max() + 1.0
    np.testing.assert_allclose(traj.q, q, rtol=0, atol=8e-15 * scale)
    np.testing.assert_allclose(traj.dq, dq, rtol=0, atol=1e-13 * scale / T)
    np.testing.assert_allclose(traj.ddq, ddq, rtol=0, atol=1e-12 * scale / T**2)


@given(ANGLES, ANGLES, DURATION)
def test_rest_at_both_ends_to_the_last_bit(q0: np.ndarray, qf: np.ndarray, T: float) -> None:
    t = np.array([-1.0, 0.0, T, T + 1.0])
    traj = ck.cycloidal(q0, qf, T, t)
    np.testing.assert_array_equal(traj.q[:2], [q0, q0])
    np.testing.assert_array_equal(traj.q[2:], [qf, qf])
    np.testing.assert_array_equal(traj.dq, 0.0)
    np.testing.assert_array_equal(traj.ddq, 0.0)


def test_standstill_is_clean() -> None:
    q0 = np.array([0.1, -0.7, 0.3, 1e-300])
    traj = ck.cycloidal(q0, q0, 1.0, np.linspace(0, 1, 17))
    np.testing.assert_array_equal(traj.q, np.broadcast_to(q0, (17, 4)))
    np.testing.assert_array_equal(traj.dq, 0.0)
    np.testing.assert_array_equal(traj.ddq, 0.0)


@given(st.floats(0.1, 10.0), st.floats(-2.0, 2.0))
def test_peaks_at_half_and_quarter(T: float, delta: float) -> None:
    traj = ck.cycloidal([0.0], [delta], T, np.array([T / 4, T / 2]))
    # abs_tol: a subnormal delta (hypothesis found 2.2e-309) keeps fewer than 53 bits, so
    # the relative error of any rounding there exceeds 1e-14; 1e-300 is far below it.
    peak_velocity, peak_acceleration = 2 * abs(delta) / T, 2 * math.pi * abs(delta) / T**2
    assert math.isclose(abs(traj.dq[1, 0]), peak_velocity, rel_tol=1e-14, abs_tol=1e-300)
    assert math.isclose(abs(traj.ddq[0, 0]), peak_acceleration, rel_tol=1e-14, abs_tol=1e-300)


def test_batch_equals_single() -> None:
    rng = np.random.default_rng(0)
    q0, qf = rng.uniform(-2, 2, (300, 4)), rng.uniform(-2, 2, (300, 4))
    T, t0 = rng.uniform(0.5, 3, 300), rng.uniform(-1, 1, 300)
    t = np.linspace(-1, 4, 64)
    batch = ck.cycloidal(q0, qf, T, t, t0=t0)
    assert batch.q.shape == (300, 64, 4)
    for b in range(0, 300, 37):
        single = ck.cycloidal(q0[b], qf[b], T[b], t, t0=t0[b])
        np.testing.assert_array_equal(batch.q[b], single.q)
        np.testing.assert_array_equal(batch.dq[b], single.dq)
        np.testing.assert_array_equal(batch.ddq[b], single.ddq)


def test_broadcasting_and_any_joint_count() -> None:
    q0 = np.zeros(7)
    qf = np.ones((5, 7))
    traj = ck.cycloidal(q0, qf, np.linspace(1, 2, 5), np.linspace(0, 2, 9))
    assert traj.q.shape == (5, 9, 7) and traj.n_joints == 7 and traj.n_samples == 9
    traj = ck.cycloidal([0.0, 1.0], [1.0, 0.0], [1.0, 2.0], np.linspace(0, 2, 9))
    assert traj.q.shape == (2, 9, 2)


def test_float32_output_and_read_only() -> None:
    traj = ck.cycloidal(np.zeros(4), np.ones(4), 1.0, np.linspace(0, 1, 11), dtype=np.float32)
    assert traj.q.dtype == np.float32
    np.testing.assert_allclose(traj.q[-1], 1.0)
    with pytest.raises(ValueError, match="read-only"):
        traj.q[0, 0] = 1.0


def test_min_duration_meets_the_limits_exactly() -> None:
    rng = np.random.default_rng(1)
    q0, qf = rng.uniform(-1.5, 1.5, (50, 4)), rng.uniform(-1.5, 1.5, (50, 4))
    vmax, amax = np.array([0.5, 0.4, 0.6, 1.0]), 1.2
    T = ck.min_duration(q0, qf, vmax, amax)
    assert T.shape == (50,)
    traj = ck.cycloidal(q0, qf, T, np.linspace(0, 1, 4001)[None, :].repeat(1, 0)[0] * T.max())
    check = ck.check_limits(traj, vmax=vmax, amax=amax)
    assert check.ok
    # The binding limit is met, not merely respected: analytically at the peak.
    peak_v = 2 * np.abs(qf - q0) / T[:, None] / vmax
    peak_a = 2 * np.pi * np.abs(qf - q0) / T[:, None] ** 2 / amax
    np.testing.assert_allclose(np.maximum(peak_v, peak_a).max(axis=1), 1.0, rtol=1e-12)


def test_min_duration_standstill_and_errors() -> None:
    assert ck.min_duration([0.3, 0.2], [0.3, 0.2], 1.0, 1.0) == 0.0
    with pytest.raises(ck.InvalidArgumentError, match="vmax"):
        ck.min_duration([0.0], [1.0], 0.0, 1.0)
    with pytest.raises(ck.InvalidArgumentError, match="amax"):
        ck.min_duration([0.0], [1.0], 1.0, -2.0)
    with pytest.raises(ck.NonFiniteError, match="vmax"):
        ck.min_duration([0.0], [1.0], math.nan, 1.0)
    with pytest.raises(ck.ShapeError, match="vmax"):
        ck.min_duration([0.0, 0.0], [1.0, 1.0], [1.0, 1.0, 1.0], 1.0)


def test_controller_clock() -> None:
    t, T = ck.controller_clock(1.234)
    assert pytest.approx(1.24) == T and t[0] == 0.0 and t[-1] == pytest.approx(1.24)
    np.testing.assert_allclose(np.diff(t), 0.01)
    t, T = ck.controller_clock(1.234, round_up=False)
    assert T == 1.234 and t[-1] == 1.234 and t[-2] == pytest.approx(1.23)
    t, T = ck.controller_clock(0.3)  # 0.3 / 0.01 is 29.999999999999996
    assert len(t) == 31 and pytest.approx(0.3) == T
    traj = ck.sampled_cycloidal(np.zeros(4), np.ones(4), [0.5, 1.005])
    assert traj.n_samples == 102 and np.array_equal(traj.q[0, 50:], np.ones((52, 4)))


@pytest.mark.parametrize(
    ("kwargs", "argument", "error"),
    [
        ({"duration": 0.0}, "duration", ck.InvalidArgumentError),
        ({"duration": -1.0}, "duration", ck.InvalidArgumentError),
        ({"duration": math.inf}, "duration", ck.NonFiniteError),
        ({"duration": [1.0, 0.0]}, "duration", ck.InvalidArgumentError),
        ({"q0": [0.0, math.nan, 0.0, 0.0]}, "q0", ck.NonFiniteError),
        ({"qf": [0.0, 0.0, math.inf, 0.0]}, "qf", ck.NonFiniteError),
        ({"qf": [0.0, 0.0]}, "qf", ck.ShapeError),
        ({"q0": np.zeros((2, 3, 4))}, "q0", ck.ShapeError),
        ({"t": np.zeros((2, 2))}, "t", ck.ShapeError),
        ({"t": [0.0, math.nan]}, "t", ck.NonFiniteError),
        ({"duration": np.ones(3), "qf": np.ones((2, 4))}, "qf", ck.ShapeError),
        ({"q0": "zero"}, "q0", ck.InvalidArgumentError),
        ({"dtype": np.int32}, "dtype", ck.InvalidArgumentError),
    ],
)
def test_bad_input(kwargs: dict[str, object], argument: str, error: type) -> None:
    args: dict[str, object] = {
        "q0": np.zeros(4),
        "qf": np.ones(4),
        "duration": 1.0,
        "t": np.linspace(0, 1, 5),
    }
    args.update(kwargs)
    with pytest.raises(error) as info:
        ck.cycloidal(**args)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)


def test_trajectories_own_their_data() -> None:
    t = np.linspace(0.0, 1.0, 5)
    traj = ck.cycloidal(np.zeros(2), np.ones(2), 1.0, t)
    t[:] = 7.0  # the caller reuses its buffer
    assert traj.t.tolist() == [0.0, 0.25, 0.5, 0.75, 1.0] and not np.shares_memory(traj.t, t)
    q = np.zeros((5, 2))
    built = ck.Trajectory(np.arange(5.0), q, q, q)
    q[:] = 1.0
    assert built.q.max() == 0.0 and built.dq.max() == 0.0
    for name in ("t", "q", "dq", "ddq"):
        assert not getattr(built, name).flags.writeable
    assert built.joint_names == ("joint1", "joint2") and built.units == ("rad", "rad")
    assert built.unit(1, 2) == "rad/s^2" and built.duration == 4.0


def test_sampled_outputs_are_kept_sealed_and_equal_the_checked_constructor() -> None:
    rng = np.random.default_rng(4)
    q0, qf = rng.uniform(-1, 1, (3, 4)), rng.uniform(-1, 1, (3, 4))
    traj = ck.cycloidal(q0, qf, 1.5, np.linspace(0.0, 2.0, 33))
    for name in ("q", "dq", "ddq"):
        values = getattr(traj, name)
        assert not values.flags.writeable and not values.base.flags.writeable
        with pytest.raises(ValueError, match="WRITEABLE"):
            values.setflags(write=True)  # no one can write through it, not even its base's view
    checked = ck.Trajectory(traj.t, traj.q, traj.dq, traj.ddq)
    for name in ("t", "q", "dq", "ddq"):
        np.testing.assert_array_equal(getattr(checked, name), getattr(traj, name))
    assert (checked.joint_names, checked.units) == (traj.joint_names, traj.units)
    assert checked.positions is None and traj.positions is None and traj.waypoint_times is None


def test_sampled_times_cannot_be_made_writable() -> None:
    # The kernel-built trajectory keeps t as it keeps q: no caller can unseal and write it.
    for q0 in (np.zeros(2), np.zeros((3, 2))):
        traj = ck.cycloidal(q0, np.ones(2), 1.0, np.linspace(0.0, 1.0, 5))
        with pytest.raises(ValueError, match="WRITEABLE"):
            traj.t.setflags(write=True)
        assert traj.t.tolist() == [0.0, 0.25, 0.5, 0.75, 1.0] and traj.duration == 1.0


def test_constructed_arrays_cannot_be_made_writable() -> None:
    q = np.zeros((5, 2))
    built = ck.Trajectory(np.arange(5.0), q, q, q, positions=np.zeros((5, 3)))
    for name in ("t", "q", "dq", "ddq", "positions"):
        with pytest.raises(ValueError, match="WRITEABLE"):
            getattr(built, name).setflags(write=True)


def test_sampled_refuses_arrays_that_are_not_sealed() -> None:
    t = np.linspace(0.0, 1.0, 5).copy()  # owns its data
    writable = np.zeros((5, 2))
    sealed = np.zeros((5, 2))
    sealed.setflags(write=False)
    with pytest.raises(ck.ShapeError, match="t"):
        ck.Trajectory._sampled(t, sealed.view(), sealed.view(), sealed.view())  # t writable
    t.setflags(write=False)
    with pytest.raises(ck.ShapeError, match="q"):
        ck.Trajectory._sampled(t, writable, writable, writable)
    with pytest.raises(ck.ShapeError, match="q"):
        ck.Trajectory._sampled(t, sealed, sealed, sealed)  # owns its data: not a view
    view = sealed.view()
    with pytest.raises(ck.ShapeError, match="ddq"):
        ck.Trajectory._sampled(t, view, view, view[:4])


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"t0": "0"}, ck.InvalidArgumentError),
        ({"t0": math.nan}, ck.NonFiniteError),
        ({"t0": math.inf}, ck.NonFiniteError),
        ({"round_up": "yes"}, ck.InvalidArgumentError),
    ],
)
def test_controller_clock_refuses_bad_starts(kwargs: dict[str, object], error: type) -> None:
    with pytest.raises(error) as info:
        ck.controller_clock(1.0, **kwargs)  # type: ignore[arg-type]
    assert str(info.value).startswith(next(iter(kwargs)))


# The compiled sampler against the numpy generator it replaced (tests/reference_cycloid.py).
BIG_ANGLES = hnp.arrays(
    np.float64, (3, 4), elements=st.one_of(st.floats(-3.0, 3.0), st.floats(-1e150, 1e150))
)


@given(BIG_ANGLES, BIG_ANGLES, st.floats(0.01, 100.0), st.sampled_from([np.float64, np.float32]))
def test_kernel_equals_the_numpy_oracle(
    q0: np.ndarray, qf: np.ndarray, T: float, dtype: type[np.floating[Any]]
) -> None:
    if dtype is np.float32:
        q0, qf = np.clip(q0, -1e30, 1e30), np.clip(qf, -1e30, 1e30)
    t = np.unique(np.concatenate([np.linspace(-0.5 * T, 1.5 * T, 41), [T / 4, T / 2, T]]))
    traj = ck.cycloidal(q0, qf, T, t, dtype=dtype)
    q, dq, ddq = reference_cycloidal(q0, qf, T, t, dtype=dtype)
    assert traj.q.dtype == dtype and traj.q.shape == (3, t.size, 4)
    eps = float(np.finfo(dtype).eps)
    scale = np.maximum(np.abs(q0), np.abs(qf))[:, None, :]
    delta = np.abs(qf - q0)[:, None, :]
    assert (np.abs(traj.q - q) <= 4 * eps * scale).all()
    assert (np.abs(traj.dq - dq) <= 8 * eps * 2 * delta / T).all()
    assert (np.abs(traj.ddq - ddq) <= 8 * eps * 7 * delta / T**2).all()
    np.testing.assert_array_equal(
        traj.q[:, t >= T], np.broadcast_to(qf.astype(dtype)[:, None], q[:, t >= T].shape)
    )
    np.testing.assert_array_equal(
        traj.q[:, t <= 0], np.broadcast_to(q0.astype(dtype)[:, None], q[:, t <= 0].shape)
    )


@pytest.mark.parametrize("shape", [(1,), (3,), (2, 3)])
def test_batch_shapes_and_single_bit_for_bit(shape: tuple[int, ...]) -> None:
    rng = np.random.default_rng(len(shape))
    q0, qf = rng.uniform(-2, 2, (*shape[:-1], 4)), rng.uniform(-2, 2, (*shape[:-1], 4))
    t = np.linspace(0.0, 2.0, 300)  # more than one block of 256 samples
    traj = ck.cycloidal(q0, qf, 1.5, t)
    assert traj.q.shape == (*shape[:-1], 300, 4)
    for b in range(int(np.prod(shape[:-1]))):
        single = ck.cycloidal(q0.reshape(-1, 4)[b], qf.reshape(-1, 4)[b], 1.5, t)
        np.testing.assert_array_equal(traj.q.reshape(-1, 300, 4)[b], single.q)
        np.testing.assert_array_equal(traj.ddq.reshape(-1, 300, 4)[b], single.ddq)


def test_a_large_batch_split_over_threads_equals_its_moves() -> None:
    rng = np.random.default_rng(8)
    q0, qf = rng.uniform(-2, 2, (2000, 4)), rng.uniform(-2, 2, (2000, 4))
    T, t = rng.uniform(0.5, 2.0, 2000), np.linspace(0, 2, 200)
    batch = ck.cycloidal(q0, qf, T, t, dtype=np.float32)
    for b in (0, 999, 1999):
        single = ck.cycloidal(q0[b], qf[b], T[b], t, dtype=np.float32)
        np.testing.assert_array_equal(batch.q[b], single.q)
        np.testing.assert_array_equal(batch.dq[b], single.dq)


# Issue 10, item 10: accepted input gives finite output, else our error with the caller's values.
@pytest.mark.parametrize(
    ("q0", "qf", "duration", "dtype", "shown"),
    [
        ([0.0], [1e300], 1e-4, np.float64, "qf=1e+300"),  # ddq overflowed to inf/NaN
        ([1e308], [0.0], 1.0, np.float64, "q0=1e+308"),  # dq overflowed: NaN
        ([0.0], [1e39], 1.0, np.float32, "qf=1e+39"),  # float32 inf
        ([0.0], [1e20], 1e-10, np.float32, "duration=1e-10"),
        ([-1e38], [3e38], 1.0, np.float32, "q0=-1e+38"),
    ],
)
def test_out_of_range_moves_are_refused_showing_the_values(
    q0: list[float], qf: list[float], duration: float, dtype: type[np.floating[Any]], shown: str
) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^qf|^q0") as info:
        ck.cycloidal(q0, qf, duration, np.linspace(0, duration, 11), dtype=dtype)
    assert shown in str(info.value)


@given(
    st.floats(-1e307, 1e307),
    st.floats(-1e307, 1e307),
    st.floats(1e-300, 1e300),
    st.sampled_from([np.float64, np.float32]),
)
def test_accepted_moves_give_finite_samples(
    q0: float, qf: float, T: float, dtype: type[np.floating[Any]]
) -> None:
    t = np.array([0.0, T / 4, T / 2, 0.75 * T, T])
    try:
        traj = ck.cycloidal([q0], [qf], T, t, dtype=dtype)
    except ck.InvalidArgumentError as error:
        assert repr(q0) in str(error) and repr(qf) in str(error)
        return
    for array in (traj.q, traj.dq, traj.ddq):
        assert np.isfinite(array).all()


def test_large_but_representable_moves_are_finite() -> None:
    t = np.linspace(0, 1e-4, 11)
    traj = ck.cycloidal([0.0], [1e290], 1e-4, t)
    assert np.isfinite(traj.ddq).all() and traj.q[-1, 0] == 1e290
    traj = ck.cycloidal([1e307], [0.0], 1.0, np.linspace(0, 1, 5))
    assert np.isfinite(traj.dq).all() and traj.q[-1, 0] == 0.0
    traj = ck.cycloidal([0.0], [1e37], 1.0, np.linspace(0, 1, 5), dtype=np.float32)
    assert np.isfinite(traj.ddq).all() and traj.q[-1, 0] == np.float32(1e37)


def test_sampled_cycloidal_with_a_duration_below_one_period() -> None:
    # Was refused as "got -0.0": rounded up to whole periods it is one period.
    traj = ck.sampled_cycloidal([0.0], [1.0], 1e-12)
    np.testing.assert_array_equal(traj.t, [0.0, 0.01])
    np.testing.assert_array_equal(traj.q[:, 0], [0.0, 1.0])
    traj = ck.sampled_cycloidal([0.0], [1.0], 1e-12, round_up=False)
    assert np.isfinite(traj.ddq).all() and traj.q[-1, 0] == 1.0


def test_min_duration_of_no_joints_is_our_error() -> None:
    with pytest.raises(ck.ShapeError, match=r"^q0"):
        ck.min_duration(np.zeros(0), np.zeros(0), 1.0, 1.0)
    with pytest.raises(ck.ShapeError, match=r"^q0"):
        ck.min_duration(np.zeros((3, 0)), np.zeros((3, 0)), 1.0, 1.0)
    assert ck.min_duration(np.zeros((0, 2)), np.zeros((0, 2)), 1.0, 1.0).shape == (0,)


@pytest.mark.parametrize("field", ["t", "q", "dq", "ddq"])
def test_trajectory_refuses_non_finite_samples(field: str) -> None:
    arrays = {"t": np.linspace(0.0, 1.0, 3), "q": np.zeros((3, 2))}
    arrays |= {"dq": np.zeros((3, 2)), "ddq": np.zeros((3, 2))}
    arrays[field] = arrays[field].copy()
    arrays[field][1] = np.nan
    with pytest.raises(ck.NonFiniteError, match=rf"^{field}: .*index \(1"):
        ck.Trajectory(arrays["t"], arrays["q"], arrays["dq"], arrays["ddq"])


def test_min_duration_takes_an_infinite_limit_as_none() -> None:
    # A URDF arm has no acceleration limits: the velocity limit alone times the move.
    assert ck.min_duration([0.0, 0.0], [1.0, -0.5], [0.5, 1.0], math.inf) == 4.0
    assert float(ck.min_duration([0.0], [2.0], math.inf, 2.0 * math.pi)) == pytest.approx(
        math.sqrt(2.0)
    )
    assert ck.min_duration([0.0], [1.0], math.inf, math.inf) == 0.0


def test_min_duration_refuses_a_duration_beyond_float_range() -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^qf: .*vmax, amax"):
        ck.min_duration([0.0], [1.7e308], 0.5, 1.0)
    with pytest.raises(ck.InvalidArgumentError, match=r"^qf: .*vmax down to 5e-324"):
        ck.min_duration([0.0], [1.0], 5e-324, 1.0)


# The Trajectory value (issue 24 rel 6 and 15, issue 25.6) and the cycloid's leaks (24 fuzz).


def _move() -> ck.Trajectory:
    return ck.sampled_cycloidal(np.zeros(4), [0.5, -0.2, 0.3, 0.1], 1.0)


@pytest.mark.parametrize("field", ["q", "dq", "ddq"])
def test_ragged_lists_are_our_error_naming_the_field(field: str) -> None:
    args: dict[str, Any] = {"t": [0.0, 1.0], "q": [[0.0], [1.0]], "dq": [[0.0], [0.0]]}
    args["ddq"] = [[0.0], [0.0]]
    args[field] = [[0.0, 1.0], [2.0]]
    with pytest.raises(ck.InvalidArgumentError, match=rf"^{field}: "):
        ck.Trajectory(**args)


@pytest.mark.parametrize("t", [[0.0, 1.0, 1.0], [0.0, 2.0, 1.0], [1.0, 0.0]])
def test_times_must_strictly_increase(t: list[float]) -> None:
    q = np.zeros((len(t), 2))
    with pytest.raises(ck.InvalidArgumentError, match=r"^t: expected strictly increasing"):
        ck.Trajectory(np.array(t), q, q, q)
    with pytest.raises(ck.InvalidArgumentError, match=r"^t: "):
        ck.cycloidal(np.zeros(2), np.ones(2), 1.0, t)


@pytest.mark.parametrize("dtype", ["<f2", ">f8", ">f4", np.longdouble, "<i4"])
def test_arrays_become_native_float64(dtype: Any) -> None:
    t = np.arange(3.0).astype(dtype)
    q = (np.arange(6.0).reshape(3, 2) / 4).astype(dtype)
    move = ck.Trajectory(t, q, q, q, positions=np.zeros((3, 3), dtype=dtype))
    for name in ("t", "q", "dq", "ddq", "positions"):
        array = getattr(move, name)
        assert array.dtype == np.dtype("=f8") and array.dtype.isnative
    np.testing.assert_array_equal(move.q, q.astype(np.float64))
    np.testing.assert_array_equal(move.t, t.astype(np.float64))


def test_native_float32_is_kept() -> None:
    move = ck.sampled_cycloidal(np.zeros(2), np.ones(2), 0.1, dtype=np.float32)
    again = ck.Trajectory(move.t, move.q, move.dq, move.ddq)
    assert move.q.dtype == again.q.dtype == np.float32


@pytest.mark.parametrize("how", ["pickle", "deepcopy", "copy"])
def test_copies_and_pickles_stay_read_only(how: str) -> None:
    import copy
    import pickle

    arm = ck.CucumberArm()
    move = ck.line_move(arm, np.array(arm.ik([0.6, 0.2, 0.67]).q), [0.65, 0.2, 0.67])
    copies: dict[str, Callable[[Any], Any]] = {
        "pickle": lambda m: pickle.loads(pickle.dumps(m)),
        "deepcopy": copy.deepcopy,
        "copy": copy.copy,
    }
    other = copies[how](move)
    assert type(other) is ck.Trajectory and other.joint_names == move.joint_names
    for name in ("t", "q", "dq", "ddq", "positions", "waypoint_times"):
        array = getattr(other, name)
        np.testing.assert_array_equal(array, getattr(move, name))
        assert not array.flags.writeable
        with pytest.raises(ValueError, match=r"(?i)read-only|writeable"):
            array.setflags(write=True)
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 0.0


def test_print_is_a_one_line_summary() -> None:
    move = _move()
    text = str(move)
    assert "\n" not in text and len(text) < 200
    assert text.startswith(f"Trajectory: {move.n_samples} samples over 1 s, 4 joints")
    assert "joint1, joint2, joint3, joint4" in text and "[rad]" in text
    peak = float(np.abs(move.dq).max())
    assert f"peak |dq| {peak:.4g} rad/s" in text
    assert repr(move) == f"<{text}>"
    batch = ck.cycloidal(np.zeros((3, 2)), np.ones((3, 2)), 1.0, np.linspace(0, 1, 101))
    assert str(batch).startswith("Trajectory: 3 moves (3,), 101 samples over 1 s, 2 joints")
    many = ck.Trajectory(np.zeros(1), np.zeros((1, 9)), np.zeros((1, 9)), np.zeros((1, 9)))
    assert "joint1, joint2, joint3, joint4, joint5, ... joint9" in str(many)


@pytest.mark.parametrize("dtype", [np.array(1.0), np.array(np.float64), "float64", None])
def test_cycloid_dtype_is_checked_without_numpy_errors(dtype: Any) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^dtype: "):
        ck.cycloidal(np.zeros(2), np.ones(2), 1.0, [0.0, 0.5], dtype=dtype)
    with pytest.raises(ck.InvalidArgumentError, match=r"^dtype: "):
        ck.sampled_cycloidal(np.zeros(2), np.ones(2), 1.0, dtype=dtype)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"q0": np.zeros((0, 2))}, "q0"),
        ({"qf": np.zeros((0, 2))}, "qf"),
        ({"duration": np.zeros(0)}, "duration"),
        ({"t0": np.zeros(0)}, "t0"),
    ],
)
def test_cycloid_zero_size_inputs_are_our_error(kwargs: dict[str, Any], argument: str) -> None:
    args: dict[str, Any] = {"q0": np.zeros(2), "qf": np.ones(2), "duration": 1.0, "t0": 0.0}
    args.update(kwargs)
    with pytest.raises(ck.ShapeError, match=rf"^{argument}: "):
        ck.cycloidal(args["q0"], args["qf"], args["duration"], [0.0, 0.5], t0=args["t0"])
    if argument in ("q0", "qf", "duration"):
        with pytest.raises(ck.InvalidArgumentError, match=rf"^{argument}: "):
            ck.sampled_cycloidal(args["q0"], args["qf"], args["duration"])


def test_sampled_cycloidal_names_the_arms_joints() -> None:
    arm = ck.CucumberArm()
    move = ck.sampled_cycloidal(np.zeros(4), [0.1, 0.2, -0.2, 0.0], 0.5, arm=arm)
    assert move.joint_names == arm.joint_names
    plain = ck.sampled_cycloidal(np.zeros(4), [0.1, 0.2, -0.2, 0.0], 0.5)
    np.testing.assert_array_equal(move.q, plain.q)
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm: .*4 joints"):
        ck.sampled_cycloidal(np.zeros(3), np.ones(3), 0.5, arm=arm)
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm: "):
        ck.sampled_cycloidal(np.zeros(4), np.ones(4), 0.5, arm="arm")
