"""Unit slips refused where an arm is described: mm for m, degrees for rad."""

from __future__ import annotations

import math

import pytest

import cukekin as ck


@pytest.mark.parametrize("field", ["alpha", "theta"])
def test_an_angle_in_degrees_is_refused_with_the_radians(field: str) -> None:
    values = {"a": 0.1, "alpha": 0.0, "d": 0.0, "lower": -1.0, "upper": 1.0}
    values[field] = 90.0
    with pytest.raises(ck.InvalidArgumentError, match=rf"^{field}: .*math.radians") as info:
        ck.DHLink(**values)  # type: ignore[arg-type]
    assert info.value.argument == field


@pytest.mark.parametrize("field", ["a", "d"])
def test_a_length_in_mm_is_refused_with_the_metres(field: str) -> None:
    values = {"a": 0.1, "alpha": 0.0, "d": 0.0, field: 200.0}
    with pytest.raises(ck.InvalidArgumentError, match=rf"^{field}: .*pass 0.2") as info:
        ck.DHLink(**values)  # type: ignore[arg-type]
    assert info.value.argument == field


def test_the_cucumber_arm_refuses_lengths_in_mm() -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^l4: .*mm, pass 0.2") as info:
        ck.CucumberArm(l4=200)
    assert info.value.argument == "l4"


def test_multi_turn_limits_are_not_angles_to_refuse() -> None:
    link = ck.DHLink(a=0.1, alpha=0.0, d=0.0, lower=-3 * math.pi, upper=3 * math.pi)
    assert link.upper == 3 * math.pi


def test_the_bounds_themselves_pass() -> None:
    link = ck.DHLink(
        a=ck.MAX_LINK_LENGTH, alpha=-2 * math.pi, d=-10.0, lower=-2 * math.pi, upper=2 * math.pi
    )
    assert link.a == 10.0
    with pytest.raises(ck.InvalidArgumentError, match=r"^a:"):
        ck.DHLink(a=math.nextafter(10.0, 11.0), alpha=0.0, d=0.0)
    with pytest.raises(ck.InvalidArgumentError, match=r"^alpha:"):
        ck.DHLink(a=0.0, alpha=2 * math.pi + 1e-9, d=0.0)
