"""(cos, sin) pairs and quaternions of q must be unit vectors (cukekin.model._unit_joints)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from cukekin.model._unit_joints import UNIT_TOLERANCE, unit_spans, unit_tolerance


def _arm(*joints: tuple[Any, str]) -> ck.Arm:
    model = pin.Model()
    parent = 0
    for joint, name in joints:
        parent = model.addJoint(parent, joint, pin.SE3(np.eye(3), np.array([0.1, 0, 0])), name)
    tool = pin.SE3(np.eye(3), np.array([1.0, 0.0, 0.0]))
    model.addFrame(pin.Frame("tool", parent, 0, tool, pin.FrameType.OP_FRAME))
    return ck.Arm.from_model(model, "tool")


def _composite() -> Any:
    joint = pin.JointModelComposite()
    joint.addJoint(pin.JointModelRZ())
    joint.addJoint(pin.JointModelRUBY())
    return joint


def test_the_spans_of_each_joint_kind() -> None:
    arm = _arm(
        (pin.JointModelFreeFlyer(), "root"),
        (pin.JointModelRZ(), "plain"),
        (pin.JointModelRUBZ(), "spin"),
        (pin.JointModelSpherical(), "ball"),
        (pin.JointModelPlanar(), "slide"),
        (_composite(), "both"),
    )
    assert unit_spans(arm.model) == (
        (3, 7, "root"),
        (8, 10, "spin"),
        (10, 14, "ball"),
        (16, 18, "slide"),
        (19, 21, "both"),
    )
    assert unit_spans(ck.Arm.from_urdf(ck.CucumberArm().urdf, "tool").model) == ()


@pytest.mark.parametrize("call", ["fk", "jacobian", "check_q"])
def test_a_non_unit_continuous_joint_is_refused_naming_q_and_the_joint(call: str) -> None:
    arm = _arm((pin.JointModelRZ(), "plain"), (pin.JointModelRUBZ(), "spin"))
    good = np.array([0.3, 0.6, 0.8])
    transform = arm.fk(good)
    rotation = transform[:3, :3]
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-15)
    for bad in ([0.3, 2.0, 0.0], [[0.3, 0.6, 0.8], [0.3, 0.0, 0.0]], [0.3, 1.0 + 1e-6, 0.0]):
        with pytest.raises(ck.InvalidArgumentError, match="q") as info:
            getattr(arm, call)(bad)
        assert "'spin'" in str(info.value) and "q[..., 1:3]" in str(info.value)
    getattr(arm, call)([0.3, 1.0 + UNIT_TOLERANCE / 2, 0.0])  # rounding is accepted


def test_a_non_unit_free_flyer_quaternion_is_refused() -> None:
    arm = _arm((pin.JointModelFreeFlyer(), "root"))
    np.testing.assert_allclose(arm.fk([1, 2, 3, 0, 0, 0, 1.0])[:3, 3], [2.1, 2.0, 3.0])
    for bad in ([0, 0, 0, 0, 0, 0, 2.0], [0, 0, 0, 0, 0, 0, 0.0]):
        with pytest.raises(ck.InvalidArgumentError, match="'root'"):
            arm.fk(bad)
    with pytest.raises(ck.InvalidArgumentError, match="q_near"):
        arm.check_q([0, 0, 0, 0, 0, 0, 2.0], "q_near")


def test_a_float32_q_is_judged_by_its_own_rounding() -> None:
    """float32 (cos, sin) pairs and quaternions were always refused (1e-9 < its rounding)."""
    arm = _arm((pin.JointModelRUBZ(), "spin"), (pin.JointModelSpherical(), "ball"))
    angle = np.linspace(-3.0, 3.0, 201)
    quaternion = np.stack([np.sin(angle / 2) * 0.6, np.sin(angle / 2) * 0.8, 0 * angle], -1)
    q64 = np.concatenate([np.cos(angle)[:, None], np.sin(angle)[:, None], quaternion], -1)
    q64 = np.concatenate([q64, np.cos(angle / 2)[:, None]], -1)
    q32 = q64.astype(np.float32)
    assert np.abs(np.linalg.norm(q32.astype(np.float64)[:, :2], axis=-1) - 1).max() > 1e-9
    np.testing.assert_allclose(arm.fk(q32), arm.fk(q64), atol=1e-6)
    assert arm.check_q(q32[7]).shape == (6,)
    with pytest.raises(ck.InvalidArgumentError, match="q") as info:  # float64: as before
        arm.fk(q32.astype(np.float64))
    assert "'spin'" in str(info.value)
    for bad in ([0.6, 0.81], [0.6, 0.8 + 1e-4]):  # off the circle, in float32 too
        wrong = q32[0].copy()
        wrong[:2] = bad
        with pytest.raises(ck.InvalidArgumentError, match="q") as info:
            arm.fk(wrong)
        assert "'spin'" in str(info.value) and "q[..., 0:2]" in str(info.value)


def test_a_float16_pair_off_the_circle_is_refused() -> None:
    """float16 was allowed 16 of its epsilons (1.6e-2): a pair 1.4% off the circle passed."""
    arm = _arm((pin.JointModelRZ(), "plain"), (pin.JointModelRUBZ(), "spin"))
    for bad in ([0.3, 1.0, 0.12], [0.3, 0.6, 0.8]):  # norm 1.0072; 0.9998 (float16's rounding)
        with pytest.raises(ck.InvalidArgumentError, match="q") as info:
            arm.fk(np.array(bad, np.float16))
        assert "'spin'" in str(info.value) and "q[..., 1:3]" in str(info.value)
    assert unit_tolerance(np.dtype(np.float16)) == unit_tolerance(np.dtype(np.float32))
    exact = np.array([0.3, 0.0, 1.0], np.float16)  # a pair on the circle in float16 too
    np.testing.assert_array_equal(arm.fk(exact), arm.fk(exact.astype(np.float64)))
