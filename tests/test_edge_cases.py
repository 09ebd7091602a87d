"""Numerical edge cases: boundaries, the base axis, limits to the ulp, odd array layouts."""

from __future__ import annotations

import math

import numpy as np
import pytest

import cukekin as ck

PAPER = np.array([0.7, 0.2, 0.67])


def test_full_stretch_reached_exactly(arm: ck.CucumberArm) -> None:
    l1, l2, l3, l4 = arm.lengths
    target = np.array([l2 + l3 + l4, 0.0, l1])  # shoulder at 0, elbow straight: a corner
    for solution in (arm.ik(target), arm.ik(target[None])):
        assert solution.ok.all() and (solution.residual < 1e-12).all()
        np.testing.assert_allclose(solution.q.reshape(4), 0.0, atol=1e-7)
    beyond = target + np.array([1e-9, 0.0, 0.0])
    assert arm.ik(beyond).status == ck.IKStatus.OUT_OF_REACH


def test_limits_exactly_and_one_ulp_beyond(arm: ck.CucumberArm) -> None:
    upper = arm.dh.upper
    assert bool(arm.within_limits(upper))
    for j in range(4):
        q = upper.copy()
        q[j] = np.nextafter(q[j], np.inf)
        assert not bool(arm.within_limits(q))
        with pytest.raises(ck.JointLimitError) as info:
            arm.require_within_limits(q)
        assert info.value.joint == arm.dh.names[j]
    # IK of a target whose configuration sits on a limit, or one ulp past it
    q = np.array([math.pi / 2, 0.5, -0.9, 0.4])
    for t1 in (math.pi / 2, np.nextafter(math.pi / 2, 4.0)):
        q[0] = t1
        solution = arm.ik(arm.tool_position(q))
        assert solution.ok and bool(arm.within_limits(solution.q))  # clipped by rounding only
    q[0] = math.pi / 2 + 1e-9  # well past the rounding: a joint-limit target
    assert arm.ik(arm.tool_position(q)).status == ck.IKStatus.JOINT_LIMIT


def test_base_axis_with_negative_zeros() -> None:
    arm = ck.CucumberArm(lower=(-1.5, -3.0, -3.0, -3.0), upper=(1.5, 3.0, 3.0, 3.0))
    for x, y in ((0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0)):
        solution = arm.ik([x, y, 0.6])
        assert solution.status == ck.IKStatus.SINGULAR and solution.q[0] == 0.0
        assert solution.residual < 1e-15


@pytest.mark.parametrize("n", [0, 1, 2])
def test_tiny_batches(arm: ck.CucumberArm, n: int) -> None:
    targets = np.tile(PAPER, (n, 1))
    solution = arm.ik(targets)
    assert solution.q.shape == (n, 4) and solution.status.shape == (n,)
    assert arm.fk(np.zeros((n, 4))).shape == (n, 4, 4)
    assert arm.jacobian(np.zeros((n, 4))).shape == (n, 6, 4)


def test_float32_int_and_layouts(arm: ck.CucumberArm) -> None:
    reference = arm.ik(np.tile(PAPER, (6, 1))).q
    variants = [
        np.tile(PAPER, (6, 1)).astype(np.float32),
        np.asfortranarray(np.tile(PAPER, (6, 1))),
        np.tile(PAPER, (12, 1))[::2],
        np.tile(PAPER, (6, 2))[:, :3],  # rows 48 bytes apart
    ]
    read_only = np.tile(PAPER, (6, 1))
    read_only.setflags(write=False)
    variants.append(read_only)
    for targets in variants[1:]:
        np.testing.assert_array_equal(arm.ik(targets).q, reference)
    single32 = arm.ik(variants[0]).q  # float32 rounding of the target moves the answer
    np.testing.assert_allclose(single32, reference, atol=1e-6)
    q = np.tile(np.radians([15.95, 55.82, -33.48, -22.34]), (5, 1))
    for layout in (np.asfortranarray(q), np.tile(q, (1, 2))[:, :4], q.astype(np.float32)):
        np.testing.assert_allclose(arm.fk(layout), arm.fk(q), atol=1e-6)
    assert arm.fk(np.zeros(4, dtype=np.int64)).shape == (4, 4)


def test_ten_million_targets(arm: ck.CucumberArm) -> None:
    targets = np.tile([[0.7, 0.2, 0.67], [0.75, -0.15, 0.45]], (5_000_000, 1))
    solution = arm.ik(targets)
    assert solution.all_ok and solution.q.shape == (10_000_000, 4)
    np.testing.assert_allclose(solution.q[-2:], arm.ik(targets[:2]).q, atol=0.0)
    del solution, targets


def test_trajectory_with_negative_zero_and_huge_angles() -> None:
    traj = ck.cycloidal([-0.0, 1e300, 0.0], [0.0, 1e300, -0.0], 1.0, np.linspace(0, 1, 5))
    assert np.isfinite(traj.q).all() and (traj.dq == 0).all()
    with pytest.raises(ck.NonFiniteError, match="qf"):
        ck.cycloidal([-1e308], [1e308], 1.0, np.linspace(0, 1, 5))  # the step overflows


@pytest.mark.parametrize("keyword", ["l1", "l2", "l3", "l4"])
@pytest.mark.parametrize("value", [1e200, 1e308, 2**1100, 0.0, -0.27, 1e-7, 1e6 * (1 + 1e-15)])
def test_lengths_outside_the_range_are_refused(keyword: str, value: float) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=rf"^{keyword}: expected ") as info:
        ck.CucumberArm(**{keyword: value})  # type: ignore[arg-type]
    assert "from 1e-06 to 1e+06 m" in str(info.value) or "float64's range" in str(info.value)


@pytest.mark.parametrize("scale", [1e-6, 1e-3, 10.0, 40.0])
def test_lengths_at_the_range_keep_ik_exact(scale: float) -> None:
    # The range: 1e-6 m to MAX_LINK_LENGTH (10 m; longer is a unit slip, tests/test_units.py).
    l1, l2, l3, l4 = (
        min(max(v * scale, 1e-6), ck.MAX_LINK_LENGTH) for v in (0.270, 0.2846, 0.433, 0.1676)
    )
    arm = ck.CucumberArm(l1=l1, l2=l2, l3=l3, l4=l4)
    q = np.radians([15.95, 55.82, -33.48, -22.34])
    target = arm.tool_position(q)
    solution = arm.ik(target)
    assert solution.ok and np.isfinite(solution.q).all()
    reach = sum(arm.lengths)
    assert float(solution.residual) <= 1e-14 * reach
    np.testing.assert_allclose(solution.q, q, atol=1e-9)
