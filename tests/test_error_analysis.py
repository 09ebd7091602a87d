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
