"""Velocity IK: damped least squares on the Jacobian, and a resolved-rate line follower."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cukekin as ck

from .conftest import constrained_q

RATES = hnp.arrays(np.float64, 4, elements=st.floats(-1.0, 1.0))
PERIOD = 0.01


@given(constrained_q(), RATES)
def test_twists_the_arm_can_make_are_followed(q: np.ndarray, dq: np.ndarray) -> None:
    arm = ck.CucumberArm()
    jac = arm.jacobian(q)
    assume_regular = abs(math.sin(q[2])) > 0.1 and arm.tool_position(q)[:2] @ [1, 1] != 0
    if not assume_regular:
        return
    twist = jac @ dq
    np.testing.assert_allclose(arm.joint_velocity(q, twist, damping=0.0), dq, atol=1e-9)
    # damped least squares shrinks each singular direction by sigma^2 / (sigma^2 + lambda^2)
    sigma_min = np.linalg.svd(jac, compute_uv=False)[-1]
    bound = (1e-4 / sigma_min) ** 2 * np.linalg.norm(dq) + 1e-9
    np.testing.assert_allclose(arm.joint_velocity(q, twist), dq, atol=max(1e-5, bound))


def test_position_plus_pitch_rate(arm: ck.CucumberArm) -> None:
    q = np.array([0.3, 0.8, -1.2, 0.4])
    jac = arm.jacobian(q)
    v, pitch_rate = np.array([0.02, -0.01, 0.03]), 0.2
    axis = jac[3:, 1]  # the shoulder axis: rotation about it is the pitch rate
    twist = np.concatenate([v, pitch_rate * axis])
    dq = arm.joint_velocity(q, twist, mask=(1, 1, 1, 1, 1, 0), damping=0.0)
    np.testing.assert_allclose(jac[:3] @ dq, v, atol=1e-12)
    assert dq[1:].sum() == pytest.approx(pitch_rate, abs=1e-12)
    # the yaw rate is not free: the position's waist rate decides it
    assert (jac @ dq)[5] == pytest.approx(dq[0], abs=1e-12)


def test_batched_and_broadcast(arm: ck.CucumberArm) -> None:
    rng = np.random.default_rng(3)
    q = np.column_stack(
        [rng.uniform(-1, 1, 20), rng.uniform(0.3, 1.2, 20), rng.uniform(-1.4, -0.3, 20)]
    )
    q = np.column_stack([q, -q[:, 1] - q[:, 2]]).reshape(4, 5, 4)
    twist = rng.uniform(-0.1, 0.1, 6)
    batch = arm.joint_velocity(q, twist, mask=(1, 1, 1, 0, 0, 0))
    assert batch.shape == (4, 5, 4)
    single = arm.joint_velocity(q[2, 3], twist, mask=(1, 1, 1, 0, 0, 0))
    # position only: J^T J has rank 3 of 4, so the damping's 1e-8 sets the conditioning and
    # the single path's Pinocchio Jacobian and the batch's closed form differ by ulps x 1e8
    np.testing.assert_allclose(batch[2, 3], single, rtol=1e-7, atol=1e-12)


def test_damping_bounds_the_rates_at_a_singularity(arm: ck.CucumberArm) -> None:
    stretched = np.array([0.0, 0.5, 0.0, -0.5])  # elbow straight
    twist = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # straight out: impossible
    dq = arm.joint_velocity(stretched, twist, mask=(1, 1, 1, 0, 0, 0), damping=0.05)
    assert np.isfinite(dq).all() and np.linalg.norm(dq) <= 1.0 / (2 * 0.05) + 1e-9
    with pytest.raises(ck.InvalidArgumentError, match=r"^damping"):
        arm.joint_velocity(
            np.array([0.0, 0.5, 0.0, -0.5]), twist, mask=(1, 1, 1, 0, 0, 0), damping=0.0
        )


def test_resolved_rate_follower_matches_line_move(arm: ck.CucumberArm) -> None:
    """Integrate dq = joint_velocity(q, [v_line; pitch rate 0]): the same motion as line_move."""
    q_start = np.array(arm.ik([0.60, 0.20, 0.67]).q)
    goal = np.array([0.68, 0.12, 0.72])
    move = ck.line_move(arm, q_start, goal)
    assert move.positions is not None
    law = ck.cycloidal(move.positions[0], goal, move.duration, move.t)  # the line's p(t)
    q = q_start.copy()
    substeps = 4
    h = PERIOD / substeps
    followed = [q.copy()]
    mask = (1, 1, 1, 1, 1, 0)

    delta = goal - move.positions[0]

    def rate(q: np.ndarray, t: float) -> np.ndarray:
        # the paper's cycloid along the segment: v = delta / T (1 - cos 2 pi tau); pitch rate 0
        v = delta / move.duration * (1.0 - math.cos(2.0 * math.pi * t / move.duration))
        return arm.joint_velocity(q, np.concatenate([v, np.zeros(3)]), mask=mask, damping=1e-6)

    for k in range(move.n_samples - 1):
        for i in range(substeps):  # RK4
            t = move.t[k] + i * h
            k1 = rate(q, t)
            k2 = rate(q + 0.5 * h * k1, t + 0.5 * h)
            k3 = rate(q + 0.5 * h * k2, t + 0.5 * h)
            k4 = rate(q + h * k3, t + h)
            q = q + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        followed.append(q.copy())
    path = np.array(followed)
    np.testing.assert_allclose(path, move.q, atol=1e-6)
    np.testing.assert_allclose(arm.tool_position(path), law.q, atol=1e-6)


@pytest.mark.parametrize(
    ("kwargs", "argument", "error"),
    [
        ({"twist": [0.0] * 5}, "twist", ck.ShapeError),
        ({"twist": [math.nan] + [0.0] * 5}, "twist", ck.NonFiniteError),
        ({"twist": np.zeros((3, 6))}, "twist", ck.ShapeError),
        ({"q": [0.0] * 3}, "q", ck.ShapeError),
        ({"mask": [1, 1, 1]}, "mask", ck.ShapeError),
        ({"mask": [-1, 1, 1, 1, 1, 1]}, "mask", ck.InvalidArgumentError),
        ({"mask": [0] * 6}, "mask", ck.InvalidArgumentError),
        ({"damping": -1.0}, "damping", ck.InvalidArgumentError),
        ({"damping": math.inf}, "damping", ck.NonFiniteError),
    ],
)
def test_errors_name_the_argument(kwargs: dict[str, object], argument: str, error: type) -> None:
    arm = ck.CucumberArm()
    home = np.tile([0.0, 0.8, -1.2, 0.4], (2, 1))
    args: dict[str, object] = {"q": home, "twist": np.zeros(6)}
    args.update(kwargs)
    q, twist = args.pop("q"), args.pop("twist")
    with pytest.raises(error) as info:
        arm.joint_velocity(q, twist, **args)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)
