"""Reachability and the (r, z) workspace boundary."""

from __future__ import annotations

import math

import numpy as np
import pytest

import cukekin as ck


def test_boundary_extremes_are_the_geometry(arm: ck.CucumberArm) -> None:
    curve = ck.workspace_boundary(arm, samples=200)
    l1, l2, l3, l4 = arm.lengths
    assert curve.shape[1] == 2 and np.array_equal(curve[0], curve[-1])
    assert math.isclose(curve[:, 0].max(), l2 + l3 + l4, abs_tol=1e-12)
    assert math.isclose(curve[:, 1].max(), l1 + l2 + l3, rel_tol=1e-4)


def test_domain_is_cut_by_the_wrist_limits() -> None:
    arm = ck.CucumberArm(lower=(-1.5, 0.0, -1.5, -0.5), upper=(1.5, 1.5, 0.0, 0.5))
    domain = ck.joint_domain(arm)
    sums = [t2 + t3 for t2, t3 in domain]
    assert min(sums) >= -0.5 - 1e-12 and max(sums) <= 0.5 + 1e-12
    impossible = ck.CucumberArm(lower=(-1.5, 0.0, -0.2, 1.0), upper=(1.5, 0.2, 0.0, 1.5))
    assert ck.workspace_boundary(impossible, pitch=0.0).shape == (0, 2)


def test_inside_reachable_outside_not(arm: ck.CucumberArm) -> None:
    rng = np.random.default_rng(0)
    corners = np.array(ck.joint_domain(arm))
    centre = corners.mean(axis=0)
    weights = rng.dirichlet(np.ones(len(corners)), 500)
    inner = centre + 0.999 * (weights @ corners - centre)
    q = np.column_stack([rng.uniform(-1.5, 1.5, 500), inner, -inner.sum(axis=1)])
    assert arm.reachable(arm.tool_position(q)).all()
    far = [[1.0, 0.0, 0.27], [0.0, 0.0, 2.0], [0.2, 0.0, 0.27], [-0.5, 0.0, 0.5]]
    assert not arm.reachable(far).any()


def test_bad_samples(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="samples"):
        ck.workspace_boundary(arm, samples=1)
    with pytest.raises(ck.NonFiniteError, match="pitch"):
        ck.workspace_boundary(arm, pitch=math.inf)


def test_only_the_cucumber_arm_has_this_workspace() -> None:
    generic = ck.Arm(ck.CucumberArm().dh)  # same table, but no closed-form geometry
    for call in (ck.workspace_boundary, ck.joint_domain):
        with pytest.raises(ck.InvalidArgumentError, match=r"^arm: expected a CucumberArm"):
            call(generic)  # type: ignore[arg-type]


def test_joint_domain_checks_pitch(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^pitch: expected a real number"):
        ck.joint_domain(arm, "0")  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match=r"^pitch: .*float64's range"):
        ck.joint_domain(arm, 2**1100)
    assert ck.joint_domain(arm, np.float32(0.0)) == ck.joint_domain(arm, 0.0)


def test_samples_any_integer_type(arm: ck.CucumberArm) -> None:
    reference = ck.workspace_boundary(arm, samples=8)
    for samples in (np.int64(8), np.uint8(8), np.array(8)):
        np.testing.assert_array_equal(ck.workspace_boundary(arm, samples=samples), reference)  # type: ignore[arg-type]
    for bad in (8.0, True, 2**70):
        with pytest.raises(ck.InvalidArgumentError, match=r"^samples: expected an integer"):
            ck.workspace_boundary(arm, samples=bad)  # type: ignore[arg-type]


def test_boundary_is_read_only_for_good(arm: ck.CucumberArm) -> None:
    curve = ck.workspace_boundary(arm, samples=4)
    assert not curve.flags.writeable
    with pytest.raises(ValueError, match="WRITEABLE"):
        curve.setflags(write=True)


def test_limits_near_float_range_stay_finite() -> None:
    wide = ck.CucumberArm(lower=(-1.7e308,) * 4, upper=(1.7e308,) * 4)
    for pitch in (0.0, 1e308, -1.7e308):
        curve = ck.workspace_boundary(wide, pitch=pitch, samples=4)
        assert curve.shape[0] > 0 and np.isfinite(curve).all()
    corners = np.array(ck.joint_domain(wide))
    assert np.isfinite(corners).all() and np.abs(corners).max() == 1.7e308  # exact scaling
