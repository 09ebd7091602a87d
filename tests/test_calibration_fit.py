"""calibrate: the issue's targets on the simulated arm, what it identifies, and bad data."""

from __future__ import annotations

import math

import numpy as np
import pytest

import cukekin as ck

from .calibration_cases import NOISE, fitted, rms, scenario


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_held_out_positions_predicted_to_0_02_mm(seed: int) -> None:
    case = scenario(seed)
    result = fitted(seed)
    error = rms(result.predict(case.q_held) - case.exact_held)
    assert error <= 0.02e-3
    # the nominal model, even in its best-fitting frame, is millimetres off
    assert result.rms_nominal > 2e-3
    assert result.rms < 0.03e-3


def test_a_geometric_fit_of_a_compliant_arm_visibly_misses() -> None:
    case = scenario()
    rigid = fitted(compliance=False)
    compliant = fitted()
    missed = rms(rigid.predict(case.q_held) - case.exact_held)
    reached = rms(compliant.predict(case.q_held) - case.exact_held)
    assert missed > 0.3e-3 and missed > 20 * reached
    assert rigid.rms > 10 * compliant.rms  # the fit itself cannot explain the sag


def test_a_rigid_arm_needs_no_compliance() -> None:
    case = scenario(compliant=False)
    result = fitted(compliant=False, compliance=False)
    assert rms(result.predict(case.q_held) - case.exact_held) <= 0.02e-3
    np.testing.assert_array_equal(result.compliance, 0.0)


def test_the_fit_residual_is_the_noise() -> None:
    result = fitted()
    dof = 3 * result.q.shape[0] - len(result.identified)
    # E|r|^2 = 3 sigma^2 (3N - k) / 3N per point
    expected = NOISE * math.sqrt(3.0 * dof / (3 * result.q.shape[0]))
    assert 0.6 * expected < result.rms < 1.5 * expected
    np.testing.assert_allclose(
        result.residuals, result.positions - result.predict(result.q), atol=1e-12
    )


def test_compliances_within_a_few_percent() -> None:
    result = fitted()
    truth = scenario().real.compliance
    for i in (1, 2, 3):
        p = result.parameter(f"c{i + 1}")
        assert p.identified and p.standard_error > 0.0
        # the torques come from the nominal URDF's masses, the real arm's differ by a
        # percent or two (its links are millimetres longer or shorter): a bias the
        # standard errors, which count only the noise, do not cover
        assert abs(p.value - truth[i]) < 0.1 * truth[i]


def test_geometry_within_its_standard_errors() -> None:
    result = fitted()
    real, nominal = scenario().real.table.links, scenario().arm.dh.links
    for name, i in (("a", 1), ("a", 2), ("alpha", 0), ("alpha", 1), ("theta", 1), ("theta", 2)):
        p = result.parameter(f"{name}{i + 1}")
        truth = getattr(real[i], name) - getattr(nominal[i], name)
        assert abs(p.change - truth) < 4 * p.standard_error, p
        assert p.standard_error < (1e-5 if p.unit == "m" else 1e-4)


def test_what_cannot_be_identified_is_fixed_and_named() -> None:
    result = fitted()
    # the waist carries no gravity torque; its zero and d1 move like the instrument frame;
    # the last link moves like the tool point
    for name in ("c1", "theta1", "d1", "theta4", "a4", "d4", "alpha4"):
        assert name in result.fixed
        p = result.parameter(name)
        assert p.value == p.nominal and p.standard_error == 0.0
    for name in ("a2", "a3", "alpha1", "theta2", "theta3", "tool_x", "frame_rz", "c2"):
        assert name in result.identified
    assert 1.0 <= result.condition <= 1e4 and result.rank >= len(result.identified)
    with pytest.raises(ck.InvalidArgumentError, match="name"):
        result.parameter("nope")


def test_a_known_frame_identifies_the_waist_zero() -> None:
    case = scenario()
    frame = case.real.transform_base_to_instrument
    result = ck.calibrate(case.arm, case.q, case.measured, frame=frame, compliance=True)
    assert "theta1" in result.identified and "d1" in result.identified
    truth = case.real.table.links[0]
    for name, value in (("theta1", truth.theta), ("d1", truth.d)):
        p = result.parameter(name)
        assert abs(p.value - value) < 5 * p.standard_error + 1e-7
    np.testing.assert_array_equal(result.transform_base_to_instrument, frame)
    assert rms(result.predict(case.q_held) - case.exact_held) <= 0.02e-3


def test_a_weight_counts_like_a_repeated_measurement() -> None:
    case = scenario(compliant=False)
    q, p = case.q[:20], case.measured[:20]
    weights = np.ones(20)
    weights[3] = 2.0
    weighted = ck.calibrate(case.arm, q, p, weights=weights)
    # A second reading of pose 3 (1e-12 m from the first: other noise); the same row
    # pasted again is no reading, and is refused (test_calibration_hostile.py).
    again = p[3:4] + 1e-12
    repeated = ck.calibrate(case.arm, np.vstack([q, q[3:4]]), np.vstack([p, again]))
    np.testing.assert_allclose(
        weighted.predict(case.q_held), repeated.predict(case.q_held), atol=1e-9
    )
    with pytest.raises(ck.InvalidArgumentError, match="one row per reading"):
        ck.calibrate(case.arm, np.vstack([q, q[3:4]]), np.vstack([p, p[3:4]]))


def test_results_are_read_only_copies() -> None:
    case = scenario()
    q = np.array(case.q)
    result = ck.calibrate(case.arm, q, case.measured)
    q[0, 0] = 9.0
    assert result.q[0, 0] != 9.0
    for array in (
        result.q,
        result.residuals,
        result.compliance,
        result.transform_base_to_instrument,
    ):
        with pytest.raises(ValueError):
            array[...] = 0.0


def test_bad_data_gets_errors_that_name_the_problem() -> None:
    case = scenario()
    arm, q, p = case.arm, case.q, case.measured
    with pytest.raises(
        ck.InvalidArgumentError, match="positions: expected at least 11 measurements"
    ):
        ck.calibrate(arm, q[:8], p[:8], compliance=True)
    with pytest.raises(ck.InvalidArgumentError, match=r"q: .*several configurations"):
        ck.calibrate(arm, np.tile(q[0], (30, 1)), p)
    nan = np.array(p)
    nan[[4, 7], 1] = np.nan
    with pytest.raises(ck.NonFiniteError, match=r"positions: .*rows \[4, 7\]"):
        ck.calibrate(arm, q, nan)
    with pytest.raises(ck.ShapeError, match="positions"):
        ck.calibrate(arm, q, p[:-1])
    with pytest.raises(ck.ShapeError, match="q"):
        ck.calibrate(arm, q[:, :3], p)
    with pytest.raises(ck.ShapeError, match="weights"):
        ck.calibrate(arm, q, p, weights=np.ones(3))
    with pytest.raises(ck.InvalidArgumentError, match="weights"):
        ck.calibrate(arm, q, p, weights=-np.ones(30))
    with pytest.raises(ck.InvalidArgumentError, match="arm"):
        ck.calibrate("arm", q, p)  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="frame"):
        ck.calibrate(arm, q, p, frame=np.ones((4, 4)))


def test_an_ill_conditioned_set_is_refused() -> None:
    case = scenario()
    q = np.tile(case.q[0], (30, 1))
    q[:, 0] = np.linspace(-1.0, 1.0, 30)  # only the waist turns: one circle of points
    positions = case.real.measure(q)
    with pytest.raises(ck.InvalidArgumentError, match=r"q: .*ill-conditioned set"):
        ck.calibrate(case.arm, q, positions)


def test_arms_from_urdf_cannot_be_calibrated() -> None:
    case = scenario()
    arm = ck.Arm.from_urdf(case.arm.urdf, "tool")
    with pytest.raises(ck.InvalidArgumentError, match="arm: expected an Arm built from a D-H"):
        ck.calibrate(arm, case.q, case.measured)


def test_a_tight_max_condition_is_named_not_q() -> None:
    """The fuzz found max_condition=3 refused as an ill-conditioned q: the limit is the cause."""
    case = scenario()
    with pytest.raises(ck.InvalidArgumentError, match=r"^max_condition: .*default") as info:
        ck.calibrate(case.arm, case.q, case.measured, max_condition=np.array(3))  # type: ignore[arg-type]
    assert info.value.argument == "max_condition"
    alike = np.repeat(case.q[:1], 30, axis=0) + 1e-4 * np.arange(30)[:, None]  # q at fault
    with pytest.raises(ck.InvalidArgumentError, match=r"^q: .*ill-conditioned"):
        ck.calibrate(case.arm, alike, case.real.measure(alike, noise=0.0), max_condition=3.0)
