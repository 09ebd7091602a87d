"""The tool's path: batch FK of a trajectory, limits on the samples, keep-out zones."""

from __future__ import annotations

import math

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


def test_a_single_zone_needs_no_list(arm: ck.CucumberArm) -> None:
    traj = ck.sampled_cycloidal([0.0, 0.8, -1.2, 0.4], [0.0, 0.2, -0.2, 0.0], 2.0)
    row = ck.KeepOutHalfSpace(normal=(1.0, 0.0, 0.0), offset=0.8)
    single, listed = ck.check_path(arm, traj, row), ck.check_path(arm, traj, [row])
    assert single.first_violation == listed.first_violation is not None
    np.testing.assert_array_equal(single.collisions, listed.collisions)
    with pytest.raises(ck.InvalidArgumentError, match=r"^keep_out"):
        ck.check_path(arm, traj, 3)
    with pytest.raises(ck.InvalidArgumentError, match=r"^trajectory"):
        ck.check_path(arm, ck.sampled_cycloidal([0.0], [1.0], 1.0))
    with pytest.raises(ck.InvalidArgumentError, match=r"^points"):
        row.contains("here")
    with pytest.raises(ck.ShapeError, match=r"^points"):
        ck.KeepOutBox(lower=(0, 0, 0), upper=(1, 1, 1)).contains([0.5, 0.5])


def test_checks_hand_out_read_only_copies(arm: ck.CucumberArm) -> None:
    traj = ck.sampled_cycloidal([0.0, 0.8, -1.2, 0.4], [0.5, 0.9, -0.6, -0.3], 1.0)
    path = ck.check_path(arm, traj, ck.KeepOutBox(lower=(0, 0, 0), upper=(0.1, 0.1, 0.1)))
    limits = ck.check_limits(traj, arm)
    for array in (path.positions, path.in_limits, path.collisions):
        assert not array.flags.writeable
    for array in (limits.velocity_ratio, limits.acceleration_ratio, limits.position_ok):
        assert not array.flags.writeable
    ratio = np.array([0.5])
    check = ck.LimitCheck(True, ratio, ratio, np.array([True]))
    ratio[0] = 9.0
    assert check.velocity_ratio[0] == 0.5
    with pytest.raises(ck.InvalidArgumentError, match=r"^ok"):
        ck.LimitCheck("yes", ratio, ratio, np.array([True]))  # type: ignore[arg-type]
    with pytest.raises(ck.ShapeError, match=r"^acceleration_ratio"):
        ck.LimitCheck(True, ratio, np.zeros(2), np.array([True]))
    with pytest.raises(ck.InvalidArgumentError, match=r"^position_ok"):
        ck.LimitCheck(True, ratio, ratio, np.array([1.0]))
    with pytest.raises(ck.ShapeError, match=r"^in_limits"):
        ck.PathCheck(np.zeros((4, 3)), np.ones(3, dtype=bool), np.zeros((4, 0), bool), True)


def test_check_limits_takes_the_arms_limits(arm: ck.CucumberArm) -> None:
    gentle = ck.sampled_cycloidal([0.0, 0.8, -1.2, 0.4], [0.2, 0.8, -1.2, 0.4], 2.0)
    fast = ck.sampled_cycloidal([0.0, 0.8, -1.2, 0.4], [1.2, 0.8, -1.2, 0.4], 0.5)
    assert ck.check_limits(gentle, arm).ok
    check = ck.check_limits(fast, arm)
    assert not check.ok
    assert check.velocity_ratio[0] == pytest.approx(2 * 1.2 / 0.5 / arm.velocity_limit[0])
    # a given limit replaces the arm's
    assert ck.check_limits(fast, arm, vmax=10.0, amax=100.0).ok
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm"):
        ck.check_limits(fast)  # a check of nothing
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm"):
        ck.check_limits(ck.sampled_cycloidal([0.0], [1.0], 1.0), arm)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"vmax": -1.0}, "vmax"),
        ({"vmax": 0.0}, "vmax"),
        ({"amax": -1.0}, "amax"),
        ({"amax": [1.0, 2.0]}, "amax"),
        ({"vmax": math.nan}, "vmax"),
        ({"lower": math.nan}, "lower"),
        ({"vmax": 1.0, "rtol": -1.0}, "rtol"),
        ({"vmax": 1.0, "rtol": 0.5}, "rtol"),
    ],
)
def test_limits_must_be_positive_and_not_nan(kwargs: dict[str, object], argument: str) -> None:
    fast = ck.sampled_cycloidal([0.0] * 4, [1.0] * 4, 0.1)
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.check_limits(fast, **kwargs)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)


def test_half_space_normal_of_huge_entries_is_normalised() -> None:
    # |(1e300, 1e300, 0)| overflows: dividing by it once gave a zero normal.
    zone = ck.KeepOutHalfSpace((1e300, 1e300, 0.0), 0.5)
    normal = np.asarray(zone.normal, dtype=np.float64)
    np.testing.assert_allclose(normal, np.array([math.sqrt(0.5), math.sqrt(0.5), 0.0]), rtol=1e-15)
    assert zone.contains([[1.0, 1.0, 0.0], [0.0, 0.0, 0.0]]).tolist() == [True, False]


def test_infinite_limits_mean_none_and_nan_is_refused() -> None:
    move = ck.sampled_cycloidal(np.zeros(2), np.ones(2), 1.0)
    check = ck.check_limits(move, vmax=math.inf, amax=[math.inf, 10.0], lower=-math.inf)
    assert check.ok and (check.velocity_ratio == 0.0).all()
    assert check.acceleration_ratio[0] == 0.0 and 0.0 < check.acceleration_ratio[1] < 1.0
    for name in ("vmax", "amax", "lower"):
        with pytest.raises(ck.InvalidArgumentError, match=rf"^{name}: .*not NaN"):
            ck.check_limits(move, **{name: math.nan})  # type: ignore[arg-type]


def test_a_jump_between_samples_fails_whatever_the_rates_say(arm: ck.CucumberArm) -> None:
    # A hostile file: full range in one 10 ms step, its dq and ddq left at zero.
    zero = np.zeros((2, 4))
    jump = ck.Trajectory(
        t=np.array([0.0, 0.01]), q=np.array([arm.lower, arm.upper]), dq=zero, ddq=zero
    )
    check = ck.check_limits(jump, arm)
    assert not check.ok
    np.testing.assert_allclose(check.velocity_ratio, (arm.upper - arm.lower) / 0.01 / 0.5)
    # a rate that jumps between samples is an acceleration too
    steps = ck.Trajectory(
        t=np.array([0.0, 0.01, 0.02]),
        q=np.zeros((3, 4)),
        dq=np.array([[0.0] * 4, [0.4] * 4, [0.0] * 4]),
        ddq=np.zeros((3, 4)),
    )
    assert not ck.check_limits(steps, arm, vmax=10.0).ok
    assert ck.check_limits(steps, arm, vmax=10.0, amax=41.0).ok


def test_a_planned_move_passes_the_check_between_samples(arm: ck.CucumberArm) -> None:
    q0, qf = np.array([0.0, 0.2, -0.3, 0.1]), np.array([0.5, 0.8, -0.9, 0.1])
    move = ck.sampled_cycloidal(q0, qf, float(ck.min_duration(q0, qf, 0.5, 1.0)), 0.01)
    assert ck.check_limits(move, arm).ok
