"""Calibration.arm: a CucumberArm on the calibrated table, with the nominal's limits."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck

from .calibration_cases import fitted, scenario


def _calibrated() -> ck.CalibratedCucumberArm:
    arm = fitted(compliance=False).arm
    assert isinstance(arm, ck.CalibratedCucumberArm)
    return arm


def test_the_calibrated_arm_is_a_cucumber_arm_with_the_same_limits() -> None:
    # was: a plain Arm (no gripper, no wrist pitch); through its URDF, amax = inf
    result = fitted(compliance=False)
    arm = result.arm
    nominal = result.nominal
    assert isinstance(arm, ck.CucumberArm) and isinstance(arm, ck.CalibratedCucumberArm)
    assert arm.takes_pitch and not arm.ik_solver.closed_form
    for name in ("lower", "upper", "velocity_limit", "acceleration_limit"):
        np.testing.assert_array_equal(getattr(arm, name), getattr(nominal, name), err_msg=name)
    assert np.isfinite(arm.acceleration_limit).all()
    assert arm.joint_names == nominal.joint_names


def test_its_geometry_is_the_calibrated_table() -> None:
    case = scenario()
    result = fitted(compliance=False)
    arm = _calibrated()
    q = case.q_held
    plain = ck.Arm(result.table)
    np.testing.assert_allclose(arm.fk(q), plain.fk(q), atol=1e-12)
    np.testing.assert_allclose(arm.fk(q[0]), plain.fk(q[0]), atol=1e-12)
    np.testing.assert_allclose(arm.jacobian(q), plain.jacobian(q), atol=1e-12)
    np.testing.assert_allclose(arm.tool_position(q), np.asarray(plain.fk(q))[:, :3, 3], atol=1e-12)
    # ... and not the nominal's: millimetres apart
    assert np.linalg.norm(arm.tool_position(q) - case.arm.tool_position(q), axis=1).min() > 1e-4
    frame = result.transform_base_to_instrument
    predicted = arm.tool_position(q) @ frame[:3, :3].T + frame[:3, 3]
    np.testing.assert_allclose(predicted, result.predict(q), atol=1e-12)  # rigid fit


@settings(deadline=None, max_examples=25)
@given(
    st.floats(-1.2, 1.2),
    st.floats(0.3, 1.3),
    st.floats(-1.3, -0.2),
    st.floats(-0.3, 0.3),
)
def test_ik_inverts_fk_with_the_wrist_pitch(t1: float, t2: float, t3: float, pitch: float) -> None:
    arm = _calibrated()
    q = np.array([t1, t2, t3, 0.0])
    theta = np.array([link.theta for link in arm.dh.links])
    q[3] = pitch - (q[1:3] + theta[1:3]).sum() - theta[3]  # the links' pitch, zeros included
    if not arm.within_limits(q):
        return
    target = arm.tool_position(q)
    solution = arm.ik(target, pitch=pitch)
    if not solution.ok:  # the nominal seed's branch left the limits: a status, never NaN as OK
        assert np.isnan(solution.q).all()
        return
    np.testing.assert_allclose(arm.tool_position(solution.q), target, atol=1e-8)
    links = solution.q + theta
    assert abs(links[1:].sum() - pitch) < 1e-9


def test_ik_statuses_and_refusals() -> None:
    arm = _calibrated()
    solution = arm.ik([[0.7, 0.2, 0.67], [3.0, 0.0, 0.5], [np.nan, 0.0, 0.0]])
    assert solution.status_names.tolist() == ["OK", "OUT_OF_REACH", "NON_FINITE"]
    with pytest.raises(ck.UnreachableTarget):
        arm.ik([3.0, 0.0, 0.5], strict=True)
    with pytest.raises(ck.InvalidArgumentError, match=r"^q_near: "):
        arm.ik([0.7, 0.2, 0.67], q_near=np.zeros(4))
    with pytest.raises(ck.InvalidArgumentError, match=r"^pitch: "):
        arm.ik([0.7, 0.2, 0.67], pitch=float("nan"))


def test_every_branch_and_a_pitch_per_target() -> None:
    arm = _calibrated()
    pitches = np.array([0.0, 0.2, -0.1])
    q = np.array([[0.3, 0.9, -0.6, 0.0], [-0.4, 1.2, -1.3, 0.0], [0.1, 0.5, -0.3, 0.0]])
    theta = np.array([link.theta for link in arm.dh.links])
    q[:, 3] = pitches - (q[:, 1:3] + theta[1:3]).sum(axis=1) - theta[3]
    assert arm.within_limits(q).all()
    targets = arm.tool_position(q)
    solution = arm.ik(targets, pitch=pitches)
    assert solution.all_ok
    np.testing.assert_allclose(arm.tool_position(solution.q), targets, atol=1e-8)
    np.testing.assert_allclose((solution.q + theta)[:, 1:].sum(axis=1), pitches, atol=1e-9)
    every = arm.ik_all(targets, pitch=pitches)
    assert every.q.shape == (3, 4, 4) and every.status.shape == (3, 4)
    ok = np.asarray(every.ok)
    assert ok[:, 0].all()  # the paper's branch, elbow up: the one ik() returns here
    np.testing.assert_allclose(every.q[:, 0], solution.q, atol=1e-9)
    reached = arm.tool_position(every.q[ok])
    np.testing.assert_allclose(reached, np.broadcast_to(targets[:, None], (3, 4, 3))[ok], atol=1e-8)
    assert np.isnan(every.q[~ok]).all()


def test_it_pickles_with_its_calibration() -> None:
    arm = fitted(compliance=False).arm
    again = pickle.loads(pickle.dumps(arm))
    assert isinstance(again, ck.CalibratedCucumberArm)
    q = scenario().q_held[:5]
    np.testing.assert_array_equal(again.fk(q), arm.fk(q))


def test_a_checker_gives_it_the_gripper() -> None:
    arm = fitted(compliance=False).arm
    checker = ck.CollisionChecker(arm, ck.Scene())
    assert any("gripper" in shape.name or "cutter" in shape.name for shape in checker.shapes)


def test_a_generic_arm_calibrates_to_a_plain_arm() -> None:
    case = scenario()
    result = ck.calibrate(ck.Arm(case.arm.dh), case.q, case.measured)
    assert type(result.arm) is ck.Arm
