"""SimulatedArm: errors of the asked size, the sag of a compliant arm, noise of the asked size."""

from __future__ import annotations

import math

import numpy as np
import pytest

import cukekin as ck

from .calibration_cases import fitted


def test_every_parameter_is_perturbed(arm: ck.CucumberArm) -> None:
    real = ck.SimulatedArm.perturbed(arm, length_error=1e-3, angle_error=math.radians(0.2), seed=3)
    lengths, angles = [], []
    for nominal, link in zip(arm.dh.links, real.table.links, strict=True):
        lengths += [link.a - nominal.a, link.d - nominal.d]
        angles += [link.theta - nominal.theta, link.alpha - nominal.alpha]
        assert (link.lower, link.upper, link.name) == (nominal.lower, nominal.upper, nominal.name)
    assert all(v != 0.0 for v in lengths + angles)
    assert 0.2e-3 < float(np.std(lengths)) < 3e-3
    assert math.radians(0.04) < float(np.std(angles)) < math.radians(0.6)
    frame = real.transform_base_to_instrument
    assert 1.5 <= np.linalg.norm(frame[:3, 3]) <= 2.5
    np.testing.assert_allclose(frame[:3, :3] @ frame[:3, :3].T, np.eye(3), atol=1e-12)


def test_a_compliant_arm_sags(arm: ck.CucumberArm) -> None:
    stiff = ck.SimulatedArm.perturbed(arm, compliance=None, seed=1)
    soft = ck.SimulatedArm.perturbed(arm, seed=1)
    q = np.array([[0.0, 0.3, -0.3, 0.0]])
    assert (stiff.joint_angles(q) == q).all()
    sag = soft.joint_angles(q) - q
    torque = ck.gravity_torque(soft.arm, soft.joint_angles(q))
    np.testing.assert_allclose(sag, soft.compliance * torque, atol=1e-14)  # the fixed point
    assert sag[0, 1] < -1e-3 and sag[0, 0] == 0.0  # the shoulder drops; the waist carries none
    frame = soft.transform_base_to_instrument
    drop = (soft.measure(q, noise=0.0) - stiff.measure(q, noise=0.0)) @ frame[:3, :3]
    assert drop[0, 2] < -1e-3  # millimetres down in the base frame


def test_noise_has_the_asked_size(arm: ck.CucumberArm) -> None:
    real = ck.SimulatedArm.perturbed(arm, seed=0)
    q = np.tile([0.1, 0.5, -0.5, 0.0], (2000, 1))
    spread = real.measure(q, noise=0.013e-3, seed=1) - real.measure(q[:1], noise=0.0)
    assert float(np.std(spread)) == pytest.approx(0.013e-3, rel=0.05)


def test_bad_arguments(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="length_error"):
        ck.SimulatedArm.perturbed(arm, length_error=-1.0)
    with pytest.raises(ck.ShapeError, match="compliance"):
        ck.SimulatedArm.perturbed(arm, compliance=[1.0, 2.0])
    with pytest.raises(ck.InvalidArgumentError, match="noise"):
        ck.SimulatedArm.perturbed(arm).measure(np.zeros((1, 4)), noise=-1.0)


def test_gravity_torque_checks_its_arguments(arm: ck.CucumberArm) -> None:
    one = ck.gravity_torque(arm, [0.0, 0.0, 0.0, 0.0])
    batch = ck.gravity_torque(arm, np.zeros((2, 3, 4)))
    assert one.shape == (4,) and batch.shape == (2, 3, 4)
    np.testing.assert_array_equal(batch[1, 2], one)
    with pytest.raises(ck.ShapeError, match="q"):
        ck.gravity_torque(arm, [0.0, 0.0])
    with pytest.raises(ck.NonFiniteError, match="q"):
        ck.gravity_torque(arm, [np.nan, 0.0, 0.0, 0.0])
    with pytest.raises(ck.InvalidArgumentError, match="arm"):
        ck.gravity_torque("arm", [0.0] * 4)  # type: ignore[arg-type]


def test_a_bad_instrument_frame_is_named_by_its_field() -> None:
    # was: "frame: ...", a name neither constructor takes
    arm = ck.CucumberArm()
    with pytest.raises(ck.InvalidArgumentError, match=r"^transform_base_to_instrument: "):
        ck.SimulatedArm(arm.dh, np.zeros(4), np.eye(4) * 2.0)
    result = fitted()
    fields = {name: getattr(result, name) for name in result.__dataclass_fields__}
    fields["transform_base_to_instrument"] = np.eye(3)
    with pytest.raises(ck.ShapeError, match=r"^transform_base_to_instrument: "):
        ck.Calibration(**fields)
