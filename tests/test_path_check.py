"""The tool's path: batch FK of a trajectory, limits on the samples, keep-out zones."""

from __future__ import annotations

import numpy as np
import pytest

import cukekin as ck


def test_path_positions_are_fk(arm: ck.CucumberArm) -> None:
    traj = ck.sampled_cycloidal([0.0, 0.8, -1.2, 0.4], [0.5, 0.9, -0.6, -0.3], 2.0)
    check = ck.check_path(arm, traj)
    np.testing.assert_allclose(check.positions[17], arm.tool_position(traj.q[17]), atol=1e-14)
    assert check.ok and check.first_violation is None


def test_keep_out_zones(arm: ck.CucumberArm) -> None:
    traj = ck.sampled_cycloidal([0.0, 0.8, -1.2, 0.4], [0.0, 0.2, -0.2, 0.0], 2.0)
    reach = ck.check_path(arm, traj).positions[:, 0]
    row = ck.KeepOutHalfSpace(normal=(1.0, 0.0, 0.0), offset=0.8)
    check = ck.check_path(arm, traj, [row])
    assert not check.ok
    assert check.first_violation == int(np.argmax(reach > 0.8))
    box = ck.KeepOutBox(lower=(0.0, -1.0, -1.0), upper=(0.1, 1.0, 1.0))
    assert ck.check_path(arm, traj, [box]).ok
    assert box.contains(np.array([[0.05, 0.0, 0.0], [0.2, 0.0, 0.0]])).tolist() == [True, False]


def test_joint_limits_on_the_samples(arm: ck.CucumberArm) -> None:
    traj = ck.sampled_cycloidal([0.0, 0.1, -0.2, 0.1], [0.0, -0.1, -0.2, 0.3], 1.0)
    assert not ck.check_path(arm, traj).ok
    check = ck.check_limits(traj, lower=arm.dh.lower, upper=arm.dh.upper)
    assert not check.ok and check.position_ok.tolist() == [True, False, True, True]


def test_bad_zones() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="upper"):
        ck.KeepOutBox(lower=(0, 0, 0), upper=(1, 1, 0))
    with pytest.raises(ck.InvalidArgumentError, match="normal"):
        ck.KeepOutHalfSpace(normal=(0, 0, 0), offset=1.0)
    with pytest.raises(ck.ShapeError, match="lower"):
        ck.KeepOutBox(lower=(0, 0), upper=(1, 1, 1))
    with pytest.raises(ck.InvalidArgumentError, match="keep_out"):
        ck.check_path(ck.CucumberArm(), ck.sampled_cycloidal([0.0] * 4, [0.1] * 4, 1.0), ["box"])
