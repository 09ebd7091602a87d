"""Hostile input to calibrate and the Calibration: each case a defect once found.

Each test names what was given and what happened before its fix (a leaked
numpy error, a silently wrong fit, a misleading message).
"""

from __future__ import annotations

import math
import tracemalloc

import numpy as np
import pytest

import cukekin as ck

from .calibration_cases import fitted, scenario


def test_zero_measurements_name_q() -> None:
    # was: numpy's "zero-size array to reduction operation maximum" leaked
    arm = ck.CucumberArm()
    with pytest.raises(ck.ShapeError, match=r"^q: expected shape \(N, 4\) with N >= 1"):
        ck.calibrate(arm, np.zeros((0, 4)), np.zeros((0, 3)))
    with pytest.raises(ck.ShapeError, match=r"^q: "):
        ck.calibrate(arm, np.zeros((0, 4)), np.zeros((0, 3)), weights=np.zeros(0))


@pytest.mark.parametrize(
    ("change", "what"),
    [
        (np.degrees, "degrees given as radians"),
        (lambda q: q + 3.0, "every row past a limit"),
        (lambda q: np.where(np.arange(len(q))[:, None] == 7, 1e200, q), "one row of 1e200"),
    ],
)
def test_angles_outside_the_joint_limits_are_refused(change: object, what: str) -> None:
    # was: fitted silently (degrees as radians gave a 0.5 m RMS "calibration")
    case = scenario()
    q = change(case.q)  # type: ignore[operator]
    with pytest.raises(ck.InvalidArgumentError, match=r"^q: .*inside the joint limits") as info:
        ck.calibrate(case.arm, q, case.measured)
    assert "rows outside them, e.g. row " in str(info.value), what


@pytest.mark.parametrize(
    ("change", "hint"),
    [
        (lambda p: p * 1e3, "millimetres given as metres? divide by 1000"),
        (lambda p: np.zeros_like(p), "one point repeated"),
        (lambda p: np.tile(p[0], (len(p), 1)), "one point repeated"),
        (lambda p: p * 1e-3, "metres given as millimetres? multiply by 1000"),
    ],
)
def test_positions_that_fit_no_rigid_motion_are_refused(change: object, hint: str) -> None:
    # was: mm as m was "ill-conditioned q"; a repeated point was fitted to an RMS
    # of 1e-15 m by shrinking the arm to nothing; then the hint said "metres, not
    # millimetres?" whichever way the units were wrong (backwards for mm given as m)
    case = scenario()
    with pytest.raises(ck.InvalidArgumentError, match=r"^positions: .*spread") as info:
        ck.calibrate(case.arm, case.q, change(case.measured))  # type: ignore[operator]
    assert hint in str(info.value)
    assert "metres, not millimetres" not in str(info.value)


def test_a_frame_beyond_a_million_metres_is_refused() -> None:
    # was: numpy overflow warnings, then a misleading "ill-conditioned" error
    case = scenario()
    frame = np.eye(4)
    frame[:3, 3] = 1e200
    with pytest.raises(ck.InvalidArgumentError, match=r"^frame: expected a translation within"):
        ck.calibrate(case.arm, case.q, case.measured, frame=frame)


def test_predicting_no_configurations_gives_no_positions() -> None:
    # was: numpy's zero-size reduction error from the compliant model
    result = fitted()
    assert result.predict(np.zeros((0, 4))).shape == (0, 3)
    assert result.predict(np.zeros((2, 0, 4))).shape == (2, 0, 3)


def test_compensating_hostile_targets_gives_statuses_not_nan() -> None:
    result = fitted()
    targets = [
        [math.nan, 0.0, 0.0],
        [math.inf, 0.0, 0.0],
        [1e300, 0.0, 0.0],
        [-1e308, 1e308, 1e308],
        [100.0, 100.0, 100.0],
    ]
    solution = result.compensate(targets, frame="instrument")
    assert not solution.ok.any()
    assert list(solution.status) == [
        ck.IKStatus.NON_FINITE,
        ck.IKStatus.NON_FINITE,
        ck.IKStatus.OUT_OF_REACH,
        ck.IKStatus.OUT_OF_REACH,
        ck.IKStatus.OUT_OF_REACH,
    ]
    assert np.isnan(solution.q).all()
    assert result.compensate(np.zeros((0, 3)), frame="base").q.shape == (0, 4)


def test_the_compliant_flag_must_be_a_bool() -> None:
    # was: any truthy value stored, so a JSON "false" loaded as compliant
    result = fitted()
    fields = {name: getattr(result, name) for name in result.__dataclass_fields__}
    with pytest.raises(ck.InvalidArgumentError, match=r"^compliant: expected True or False"):
        ck.Calibration(**{**fields, "compliant": "false"})


def test_a_large_file_does_not_balloon_memory() -> None:
    # was: about 7 copies of the whole identification Jacobian at the peak (300 MB
    # for the 60000 rows of a 4 MB CSV); now it is reduced block by block
    arm = ck.CucumberArm()
    real = ck.SimulatedArm.perturbed(arm, seed=0)
    q = np.random.default_rng(0).uniform(arm.lower, arm.upper, (8000, 4))
    measured = real.measure(q, seed=0)
    jacobian_bytes = 3 * q.shape[0] * (6 + 5 * arm.n + 3) * 8
    tracemalloc.start()
    try:
        ck.calibrate(arm, q, measured, max_iterations=3)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 3 * jacobian_bytes, f"{peak / 1e6:.1f} MB"


def test_the_blockwise_reduction_is_the_whole_jacobians() -> None:
    from cukekin.calibration._fit import nominal_parameters, reduced_jacobian
    from cukekin.calibration._model import jacobian

    case = scenario()
    q = np.tile(case.q, (40, 1))  # 1200 measurements: two blocks
    params = nominal_parameters(case.arm)
    base = case.arm.dh.transform_dh0_to_base
    torque = np.zeros_like(q)
    root_w = np.linspace(0.5, 1.5, len(q))[:, None]
    whole = (jacobian(params, base, q, torque) * root_w[..., None]).reshape(3 * len(q), -1)
    reduced = reduced_jacobian(params, base, q, torque, root_w)
    np.testing.assert_allclose(reduced.T @ reduced, whole.T @ whole, rtol=1e-10, atol=1e-10)


def test_a_float32_frame_is_accepted() -> None:
    # was: the float32 frame passed the argument check, then the Calibration built from it
    # refused it as not orthonormal to float64 precision
    case = scenario()
    frame = case.real.transform_base_to_instrument
    single = ck.calibrate(case.arm, case.q, case.measured, frame=frame.astype(np.float32))
    double = ck.calibrate(case.arm, case.q, case.measured, frame=frame)
    assert abs(single.rms - double.rms) < 1e-6


def test_readings_pasted_again_are_refused_not_counted() -> None:
    # was: the same 30 readings pasted 100 times gave standard errors 10x smaller
    # (sqrt(100)), with no word: nothing had been measured again
    case = scenario()
    q, measured = np.tile(case.q, (100, 1)), np.tile(case.measured, (100, 1))
    with pytest.raises(ck.InvalidArgumentError, match=r"^positions: expected one row per") as e:
        ck.calibrate(case.arm, q, measured)
    assert "2970 of 3000 rows repeat an earlier one" in str(e.value)
    assert "row 30 is row 0" in str(e.value)
    one = np.concatenate([case.q, case.q[5:6]]), np.concatenate([case.measured, case.measured[5:6]])
    with pytest.raises(ck.InvalidArgumentError, match=r"rows 30; row 30 is row 5"):
        ck.calibrate(case.arm, *one)


def test_a_new_reading_of_a_pose_is_a_measurement() -> None:
    # The same pose read again (other noise) is real data: accepted, and its
    # standard errors shrink only as the readings' noise averages out.
    case = scenario()
    again = case.real.measure(case.q, noise=1.3e-5, seed=99)
    both = ck.calibrate(
        case.arm, np.concatenate([case.q, case.q]), np.concatenate([case.measured, again])
    )
    once = fitted(compliance=False)
    ratio = both.parameter("a3").standard_error / once.parameter("a3").standard_error
    assert 0.4 < ratio < 1.0  # about 1/sqrt(2), not the 1/10 of a copy pasted 100 times
