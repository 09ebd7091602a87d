"""Calibration.compensate: the real tool on the targets, the wrist level, a status per target."""

from __future__ import annotations

import numpy as np
import pytest

import cukekin as ck

from .calibration_cases import fitted, scenario


def _targets(case_arm: ck.CucumberArm, real: ck.SimulatedArm) -> np.ndarray:
    """Reachable targets in the instrument frame: tool points of level-wrist poses."""
    base = np.array(
        [[0.70, 0.20, 0.67], [0.60, -0.30, 0.50], [0.80, 0.0, 0.30], [0.45, 0.35, 0.80]]
    )
    frame = real.transform_base_to_instrument
    out: np.ndarray = base @ frame[:3, :3].T + frame[:3, 3]
    return out


@pytest.mark.parametrize("seed", [0, 1])
def test_compensated_targets_are_reached_within_0_05_mm(seed: int) -> None:
    case = scenario(seed)
    result = fitted(seed)
    targets = _targets(case.arm, case.real)
    solution = result.compensate(targets, frame="instrument")
    assert solution.all_ok and solution.q.shape == (4, 4)
    assert case.arm.within_limits(solution.q).all()
    reached = case.real.measure(solution.q, noise=0.0)
    assert np.linalg.norm(reached - targets, axis=1).max() <= 0.05e-3
    assert float(np.max(solution.residual)) < 1e-8  # the model's own residual
    # the paper's IK on the nominal arm misses the real tool by millimetres
    frame = result.transform_base_to_instrument
    nominal = case.arm.ik((targets - frame[:3, 3]) @ frame[:3, :3]).q
    assert np.linalg.norm(case.real.measure(nominal, noise=0.0) - targets, axis=1).min() > 1e-3


def test_the_wrist_is_level_on_the_deflected_links() -> None:
    case = scenario()
    result = fitted()
    for pitch in (0.0, 0.2):
        solution = result.compensate(_targets(case.arm, case.real), frame="instrument", pitch=pitch)
        links = np.array(result.table.links)
        theta = np.array([link.theta for link in links])
        from cukekin.calibration import _model

        torque = _model.deflected_torque(case.arm, result._model(), solution.q)
        angles = solution.q + theta + result.compliance * torque
        np.testing.assert_allclose(angles[:, 1:].sum(axis=1), pitch, atol=1e-9)
        # the real links: level to within the zero errors a position cannot show (theta4)
        real = case.real.joint_angles(solution.q) + [link.theta for link in case.real.table.links]
        assert np.abs(real[:, 1:].sum(axis=1) - pitch).max() < np.radians(1.5)


def test_a_status_per_target() -> None:
    case = scenario()
    result = fitted()
    good = _targets(case.arm, case.real)[0]
    frame = case.real.transform_base_to_instrument
    far = frame[:3, :3] @ np.array([3.0, 0.0, 0.5]) + frame[:3, 3]
    behind = frame[:3, :3] @ np.array([-0.7, -0.2, 0.67]) + frame[:3, 3]  # waist out of range
    targets = np.array([[good, far], [behind, [np.nan, 0.0, 0.0]]])
    solution = result.compensate(targets, frame="instrument")
    assert solution.q.shape == (2, 2, 4) and solution.status.shape == (2, 2)
    assert solution.status_names.tolist() == [["OK", "OUT_OF_REACH"], ["JOINT_LIMIT", "NON_FINITE"]]
    assert np.isnan(solution.q[~solution.ok]).all() and np.isfinite(solution.q[solution.ok]).all()
    one = result.compensate(good, frame="instrument")
    assert one.q.shape == (4,) and bool(one.ok)


def test_bad_arguments() -> None:
    result = fitted()
    with pytest.raises(ck.ShapeError, match="targets"):
        result.compensate(np.zeros((2, 2)), frame="base")
    with pytest.raises(ck.InvalidArgumentError, match="pitch"):
        result.compensate(np.zeros(3), frame="base", pitch=float("nan"))
    case = scenario()
    generic = ck.calibrate(ck.Arm(case.arm.dh), case.q, case.measured)
    with pytest.raises(
        ck.InvalidArgumentError, match="nominal: expected a calibration of a CucumberArm"
    ):
        generic.compensate(np.zeros(3), frame="base")


def test_the_frame_of_the_targets_must_be_said() -> None:
    # was: targets silently taken in the instrument frame (base-frame targets, as
    # Arm.ik takes them, gave commands metres off without a word)
    result = fitted()
    with pytest.raises(ck.InvalidArgumentError, match=r"^frame: expected the frame of the targets"):
        result.compensate([0.7, 0.2, 0.67])
    with pytest.raises(ck.InvalidArgumentError, match=r"^frame: .*got str 'world'"):
        result.compensate([0.7, 0.2, 0.67], frame="world")  # type: ignore[arg-type]


def test_base_and_instrument_targets_give_the_same_commands() -> None:
    case = scenario()
    result = fitted()
    in_base = np.array([[0.70, 0.20, 0.67], [0.60, -0.30, 0.50]])
    moved = result.transform_base_to_instrument
    in_instrument = in_base @ moved[:3, :3].T + moved[:3, 3]
    base = result.compensate(in_base, frame="base")
    instrument = result.compensate(in_instrument, frame="instrument")
    assert base.all_ok and instrument.all_ok
    np.testing.assert_allclose(base.q, instrument.q, atol=1e-9)
    np.testing.assert_array_equal(base.target, in_base)  # the targets as given
    assert float(np.max(base.residual)) < 1e-8  # in the base frame
    reached = case.real.measure(base.q, noise=0.0)
    assert np.linalg.norm(reached - in_instrument, axis=1).max() < 0.05e-3


def test_a_singular_newton_system_does_not_sink_the_batch() -> None:
    # numpy.linalg.solve of a stack raises for all rows when one is singular (the waist's
    # column vanishes on its axis); the step falls back to the pseudo-inverse.
    from cukekin.calibration._compensate import _steps

    system = np.stack([np.eye(4), np.diag([0.0, 1.0, 1.0, 1.0])])
    rhs = np.array([[1.0, 2.0, 3.0, 4.0], [1.0, 2.0, 3.0, 4.0]])
    steps = _steps(system, rhs)
    np.testing.assert_allclose(steps, [[1.0, 2.0, 3.0, 4.0], [0.0, 2.0, 3.0, 4.0]])
