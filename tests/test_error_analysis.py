"""Commanded vs measured: joint, summed and tool errors; offset estimates."""

from __future__ import annotations

import math

import numpy as np
import pytest

import cukekin as ck

COMMANDED = np.radians([15.95, 55.82, -33.48, -22.34])
MEASURED = np.radians([16.38, 54.90, -33.44, -24.43])  # the paper's FaroArm reading


def test_the_papers_worked_example(arm: ck.CucumberArm) -> None:
    error = ck.pose_error(arm, COMMANDED, MEASURED)
    np.testing.assert_allclose(np.degrees(error.joint), [0.43, -0.92, 0.04, -2.09], atol=1e-12)
    assert math.degrees(float(error.summed)) == pytest.approx(3.48)  # "within about 4 deg"
    exact = arm.tool_position(MEASURED) - arm.tool_position(COMMANDED)
    np.testing.assert_allclose(error.tool, exact, atol=1e-15)
    # first order agrees to a few percent for errors of a few degrees
    assert np.linalg.norm(error.tool_first_order - error.tool) < 0.05 * error.tool_distance


def test_first_order_converges_quadratically(arm: ck.CucumberArm) -> None:
    step = MEASURED - COMMANDED
    gaps = []
    for scale in (1e-2, 1e-3):
        e = ck.pose_error(arm, COMMANDED, COMMANDED + scale * step)
        gaps.append(np.linalg.norm(e.tool - e.tool_first_order))
    assert gaps[1] < gaps[0] / 50  # O(scale^2)


def test_batch_shapes(arm: ck.CucumberArm) -> None:
    q = np.tile(COMMANDED, (3, 2, 1))
    e = ck.pose_error(arm, q, q + 0.01)
    assert e.joint.shape == (3, 2, 4) and e.summed.shape == (3, 2) and e.tool.shape == (3, 2, 3)


def test_offsets_from_measured_positions(arm: ck.CucumberArm) -> None:
    rng = np.random.default_rng(0)
    q = rng.uniform(arm.dh.lower, arm.dh.upper, (15, 4))
    offsets = np.radians([0.4, -0.9, 0.1, -2.0])
    estimate = ck.estimate_joint_offsets(arm, q, positions=arm.tool_position(q + offsets))
    np.testing.assert_allclose(estimate.offsets, offsets, atol=1e-12)
    assert estimate.residual_rms < 1e-12 and estimate.iterations < 20
    noisy = arm.tool_position(q + offsets) + rng.normal(0, 0.013e-3, (15, 3))  # FaroArm noise
    rough = ck.estimate_joint_offsets(arm, q, positions=noisy)
    np.testing.assert_allclose(rough.offsets, offsets, atol=math.radians(0.05))


def test_offsets_from_measured_angles(arm: ck.CucumberArm) -> None:
    q = np.tile(COMMANDED, (4, 1))
    measured = q + np.radians([0.5, -1.0, 0.0, 0.2]) + np.radians([[0.1], [-0.1], [0.1], [-0.1]])
    estimate = ck.estimate_joint_offsets(arm, q, q_measured=measured)
    np.testing.assert_allclose(estimate.offsets, np.radians([0.5, -1.0, 0.0, 0.2]), atol=1e-15)
    assert estimate.residual_rms == pytest.approx(math.radians(0.1))


def test_bad_input(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.ShapeError, match="q_measured"):
        ck.pose_error(arm, COMMANDED, MEASURED[:3])
    with pytest.raises(ck.ShapeError, match="q_measured"):
        ck.pose_error(arm, COMMANDED, np.tile(MEASURED, (2, 1)))
    with pytest.raises(ck.InvalidArgumentError, match="arm"):
        ck.pose_error("arm", COMMANDED, MEASURED)  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="q_measured"):
        ck.estimate_joint_offsets(arm, np.tile(COMMANDED, (3, 1)))
    with pytest.raises(ck.ShapeError, match="positions"):
        ck.estimate_joint_offsets(arm, np.tile(COMMANDED, (3, 1)), positions=np.zeros((2, 3)))
    with pytest.raises(ck.ShapeError, match="q_command"):
        ck.estimate_joint_offsets(arm, COMMANDED, positions=np.zeros((1, 3)))


def test_no_poses_is_refused_not_nan(arm: ck.CucumberArm) -> None:
    empty = np.zeros((0, 4))
    with pytest.raises(ck.ShapeError, match=r"^q_command: expected shape \(K, 4\) with K >= 1"):
        ck.estimate_joint_offsets(arm, empty, q_measured=empty)
    with pytest.raises(ck.ShapeError, match=r"^q_command: .*K >= 1"):
        ck.estimate_joint_offsets(arm, empty, positions=np.zeros((0, 3)))
    with pytest.raises(ck.InvalidArgumentError, match=r"^positions: expected at least 2 poses"):
        ck.estimate_joint_offsets(
            arm, COMMANDED[None], positions=arm.tool_position(COMMANDED)[None]
        )


def test_bad_options_and_arms(arm: ck.CucumberArm) -> None:
    q = np.tile(COMMANDED, (3, 1))
    for bad in (0, True, 2.0, 10_001):
        with pytest.raises(ck.InvalidArgumentError, match=r"^iterations: expected an integer"):
            ck.estimate_joint_offsets(arm, q, q_measured=q, iterations=bad)  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm: expected an Arm"):
        ck.estimate_joint_offsets(None, q, q_measured=q)  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match=r"^positions: expected coordinates within"):
        ck.estimate_joint_offsets(arm, q, positions=np.full((3, 3), 1e300))
    with pytest.raises(ck.NonFiniteError, match=r"^positions"):
        ck.estimate_joint_offsets(arm, q, positions=np.full((3, 3), np.nan))
    with pytest.raises(ck.InvalidArgumentError, match=r"^positions: expected real numbers"):
        ck.estimate_joint_offsets(arm, q, positions="far")


def test_errors_too_large_to_represent(arm: ck.CucumberArm) -> None:
    big = np.full(4, 1e308)
    with pytest.raises(ck.NonFiniteError, match=r"^q_measured: .*difference from q_command"):
        ck.pose_error(arm, -big, big)
    with pytest.raises(ck.NonFiniteError, match=r"^q_measured: .*first-order"):
        ck.pose_error(arm, np.zeros(4), np.full(4, 1e308))  # the sum over joints overflows
    with pytest.raises(ck.NonFiniteError, match=r"^q_measured: .*mean"):
        ck.estimate_joint_offsets(
            arm, np.zeros((2, 4)), q_measured=np.array([big, big * 1.7]) / 1.0
        )
    spread = np.array([np.full(4, 1e307), np.full(4, -1e307)])  # finite errors, huge spread
    estimate = ck.estimate_joint_offsets(arm, np.zeros((2, 4)), q_measured=spread)
    np.testing.assert_array_equal(estimate.offsets, 0.0)
    assert estimate.residual_rms == pytest.approx(1e307)


def test_offsets_are_found_modulo_a_turn(arm: ck.CucumberArm) -> None:
    rng = np.random.default_rng(1)
    q = rng.uniform(arm.lower, arm.upper, (6, 4))
    offsets = np.radians([0.4, -0.9, 0.1, -2.0])
    positions = arm.tool_position(q + offsets)
    turned = ck.estimate_joint_offsets(
        arm, q + 2 * math.pi * np.array([1, -3, 0, 2]), positions=positions
    )
    np.testing.assert_allclose(turned.offsets, offsets, atol=1e-9)
    assert ((-math.pi <= turned.offsets) & (turned.offsets < math.pi)).all()


def test_results_own_read_only_data(arm: ck.CucumberArm) -> None:
    command, measured = COMMANDED.copy(), MEASURED.copy()
    error = ck.pose_error(arm, command, measured)
    arrays = [error.joint, error.summed, error.tool, error.tool_first_order, error.tool_distance]
    for array in arrays:
        assert not array.flags.writeable and not np.shares_memory(array, measured)
        with pytest.raises(ValueError, match="WRITEABLE"):
            array.setflags(write=True)
    q = np.tile(COMMANDED, (3, 1))
    estimate = ck.estimate_joint_offsets(arm, q, q_measured=q + 0.01)
    assert not estimate.offsets.flags.writeable
    mine = np.full(4, 0.01)
    kept = ck.OffsetEstimate(mine, 0.0, 1.0, 0)
    mine[0] = 5.0
    assert kept.offsets[0] == 0.01


def test_values_validate_themselves() -> None:
    with pytest.raises(ck.ShapeError, match=r"^summed: expected shape \(\)"):
        ck.PoseError(np.zeros(4), np.zeros(1), np.zeros(3), np.zeros(3))
    with pytest.raises(ck.ShapeError, match=r"^tool_first_order: expected shape \(2, 3\)"):
        ck.PoseError(np.zeros((2, 4)), np.zeros(2), np.zeros((2, 3)), np.zeros(3))
    with pytest.raises(ck.NonFiniteError, match=r"^tool"):
        ck.PoseError(np.zeros(4), np.zeros(()), np.full(3, np.nan), np.zeros(3))
    with pytest.raises(ck.InvalidArgumentError, match=r"^summed: expected sums"):
        ck.PoseError(np.zeros(4), np.array(-1.0), np.zeros(3), np.zeros(3))
    with pytest.raises(ck.ShapeError, match=r"^offsets"):
        ck.OffsetEstimate(np.zeros((2, 2)), 0.0, 1.0, 0)
    with pytest.raises(ck.NonFiniteError, match=r"^residual_rms"):
        ck.OffsetEstimate(np.zeros(4), math.nan, 1.0, 0)
    with pytest.raises(ck.InvalidArgumentError, match=r"^condition: expected a number in \[1,"):
        ck.OffsetEstimate(np.zeros(4), 0.0, 0.5, 0)
    with pytest.raises(ck.InvalidArgumentError, match=r"^iterations"):
        ck.OffsetEstimate(np.zeros(4), 0.0, 1.0, -1)
    assert ck.OffsetEstimate(np.zeros(4), 0.0, math.inf, 3).condition == math.inf
