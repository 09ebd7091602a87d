"""The servo law: interaction matrices and camera Jacobians against finite differences, the wrist
constraint, singularities, and every command within the joint, velocity and acceleration limits."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin.vision import (
    MountedCamera,
    RateLimits,
    SingularInteractionError,
    VisualServo,
    camera_jacobian,
    default_camera,
    default_mount,
    interaction_matrix,
)
from cukekin.vision._features import feature
from cukekin.vision._rotation import exp_so3, log_so3

ARM = ck.CucumberArm()
FRUIT = np.array([0.70, 0.20, 0.67])
Q = np.asarray(ARM.ik(FRUIT - [0.12, 0.03, 0.0]).q)
MOUNTED = MountedCamera(default_camera(), ARM, default_mount(ARM, Q))


@pytest.mark.parametrize("mode", ["pbvs", "ibvs"])
def test_interaction_matrix_against_finite_differences(mode: Any) -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        p = np.r_[rng.normal(size=2) * 0.05, rng.uniform(0.1, 1.0)]
        twist = rng.normal(size=6)
        h = 1e-6

        def moved(t: float, p: np.ndarray = p, twist: np.ndarray = twist) -> np.ndarray:
            rotation = exp_so3(twist[3:] * t)  # the point seen from the camera moved by twist * t
            return feature(mode, rotation.T @ (p - twist[:3] * t))

        numeric = (moved(h) - moved(-h)) / (2 * h)
        np.testing.assert_allclose(
            interaction_matrix(mode, p) @ twist, numeric, rtol=1e-6, atol=1e-7
        )


@pytest.mark.parametrize("robot", ["cucumber", "ur5"])
def test_camera_jacobian_against_finite_differences(robot: str) -> None:
    if robot == "cucumber":
        arm: ck.Arm = ARM
        q = Q
    else:
        from tests.robots import robot_arm

        arm = robot_arm("ur5")
        q = np.array([0.3, -1.2, 1.4, -0.8, 1.2, 0.4])
    mounted = MountedCamera(default_camera(), arm, default_mount(arm, q))
    jac = camera_jacobian(mounted, q)
    h = 1e-7
    for k in range(arm.n):
        d = np.zeros(arm.n)
        d[k] = h
        plus, minus = mounted.pose(q + d), mounted.pose(q - d)
        rotation = mounted.pose(q)[:3, :3]
        v = rotation.T @ (plus[:3, 3] - minus[:3, 3]) / (2 * h)
        w = log_so3(rotation.T @ plus[:3, :3] @ (rotation.T @ minus[:3, :3]).T) / (2 * h)
        np.testing.assert_allclose(jac[:3, k], v, atol=1e-6)
        np.testing.assert_allclose(jac[3:, k], w, atol=1e-6)


def _seen(q: np.ndarray, point: np.ndarray = FRUIT) -> tuple[np.ndarray, float]:
    local = MOUNTED.to_camera(point, q)
    return MOUNTED.camera.project(local), float(local[2])


@pytest.mark.parametrize("mode", ["pbvs", "ibvs"])
def test_rates_keep_the_wrist_constraint_and_reduce_the_error(mode: str) -> None:
    servo = VisualServo(MOUNTED, mode, gain=4.0)  # type: ignore[arg-type]
    goal = servo.features(*_seen(Q, FRUIT))
    q = Q + np.array([0.01, -0.008, 0.006, 0.002])
    dq = servo.rates(q, *_seen(q), goal)
    assert dq.shape == (4,)
    assert abs(dq[1] + dq[2] + dq[3]) < 1e-15  # theta2 + theta3 + theta4 does not change
    error = servo.features(*_seen(q)) - goal
    dt = 1e-3
    after = servo.features(*_seen(q + dq * dt)) - goal
    # the error decays at the gain's rate (where the arm can follow it: the pitch is kept)
    assert np.linalg.norm(after) < np.linalg.norm(error)
    rate = (np.linalg.norm(error) - np.linalg.norm(after)) / (dt * np.linalg.norm(error))
    assert rate == pytest.approx(4.0, rel=0.1)


def test_singular_configuration_is_reported() -> None:
    straight = np.array([0.0, 0.3, 0.0, -0.3])  # the elbow stretched: no radial motion
    pose = MOUNTED.pose(straight)
    fruit = pose[:3, :3] @ [0.0, 0.02, 0.15] + pose[:3, 3]
    servo = VisualServo(MOUNTED, "pbvs", damping=0.0)
    local = MOUNTED.to_camera(fruit, straight)
    with pytest.raises(SingularInteractionError, match="singular") as info:
        servo.rates(
            straight, MOUNTED.camera.project(local), float(local[2]), np.array([0.0, 0.0, 0.1])
        )
    assert info.value.sigma_min < info.value.threshold
    assert isinstance(info.value, ck.CukekinError)


def test_servo_is_checked() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="mode"):
        VisualServo(MOUNTED, "vbs")  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="gain"):
        VisualServo(MOUNTED, gain=0.0)
    with pytest.raises(ck.InvalidArgumentError, match="mounted"):
        VisualServo(None)  # type: ignore[arg-type]
    servo = VisualServo(MOUNTED)
    with pytest.raises(ck.ShapeError, match="goal"):
        servo.rates(Q, *_seen(Q), np.zeros(2))
    with pytest.raises(ck.ShapeError, match="q"):
        servo.rates(np.array([Q, Q]), *_seen(Q), np.zeros(3))


LIMITS = RateLimits.of(ARM, 0.01)


def _check_rows(rows: np.ndarray, limits: RateLimits, start: np.ndarray) -> None:
    h = limits.period
    allq = np.vstack([start, start, rows])  # from rest
    assert (allq >= limits.arm.lower).all() and (allq <= limits.arm.upper).all()
    assert (np.abs(np.diff(allq, axis=0)) <= limits.vmax * h * (1 + 1e-9)).all()
    assert (np.abs(np.diff(allq, n=2, axis=0)) <= limits.amax * h * h * (1 + 1e-9)).all()


@settings(deadline=None, max_examples=60)
@given(
    seed=st.integers(0, 2**31),
    scale=st.sampled_from([1e-3, 0.3, 3.0, 1e6]),
    start=st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4),
)
def test_every_command_keeps_the_limits(seed: int, scale: float, start: list[float]) -> None:
    rng = np.random.default_rng(seed)
    q0 = ARM.lower + np.array(start) * (ARM.upper - ARM.lower)
    q, dq, rows = q0.copy(), np.zeros(4), []
    wanted = rng.normal(size=4) * scale
    for k in range(300):
        if k % 40 == 0:
            wanted = rng.normal(size=4) * scale
            if k == 120:
                wanted[1] = math.nan  # a broken request: treated as stop
        q, dq = LIMITS.next_setpoint(q, dq, wanted)
        rows.append(q)
    rows.extend(LIMITS.stop_ramp(q, dq))
    _check_rows(np.array(rows), LIMITS, q0)


def test_a_joint_driven_into_its_limit_stops_on_it() -> None:
    q, dq, rows = np.array([0.0, 0.5, -0.5, 0.0]), np.zeros(4), []
    for _ in range(400):
        q, dq = LIMITS.next_setpoint(q, dq, np.array([10.0, 10.0, 10.0, -10.0]))
        rows.append(q)
    _check_rows(np.array(rows), LIMITS, np.array([0.0, 0.5, -0.5, 0.0]))
    np.testing.assert_allclose(
        rows[-1], [ARM.upper[0], ARM.upper[1], ARM.upper[2], ARM.lower[3]], atol=1e-3
    )
    ramp = LIMITS.stop_ramp(q, dq)
    assert len(ramp) < 3  # it arrived already slowed down


def test_the_streamer_accepts_every_command(bus: object) -> None:
    from cukekin.canbus import SetpointStreamer

    streamer = SetpointStreamer(bus, arm=ARM)
    rng = np.random.default_rng(4)
    q, dq, rows = Q.copy(), np.zeros(4), [Q.copy()]
    for k in range(200):
        q, dq = LIMITS.next_setpoint(q, dq, rng.normal(size=4) * (5.0 if k % 50 < 25 else 0.0))
        rows.append(q)
    rows.extend(LIMITS.stop_ramp(q, dq))
    streamer.check_steps(np.array(rows))
    streamer.setpoint_counts(np.array(rows))


def test_limits_are_checked() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="amax"):
        RateLimits.of(ARM, 0.01, amax=np.inf)
    with pytest.raises(ck.InvalidArgumentError, match="vmax"):
        RateLimits.of(ARM, 0.01, vmax=[1.0, 2.0])
    with pytest.raises(ck.InvalidArgumentError, match="arm"):
        RateLimits.of("arm", 0.01)  # type: ignore[arg-type]
