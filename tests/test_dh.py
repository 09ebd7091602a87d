"""D-H links and tables validate themselves."""

from __future__ import annotations

import math

import numpy as np
import pytest

import cukekin as ck
from tests.reference import random_table


def test_link_coerces_to_float_and_is_frozen() -> None:
    link = ck.DHLink(a=1, alpha=0, d=np.float64(0.5), name="j")
    assert isinstance(link.a, float) and isinstance(link.d, float)
    with pytest.raises(AttributeError):
        link.a = 2.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"a": math.nan}, "a"),
        ({"alpha": math.inf}, "alpha"),
        ({"d": "x"}, "d"),
        ({"theta": complex(1, 1)}, "theta"),
        ({"lower": 1.0, "upper": 1.0}, "lower"),
        ({"lower": 2.0, "upper": 1.0}, "lower"),
        ({"name": "bad name"}, "name"),
        ({"name": ""}, "name"),
        ({"velocity": 0.0}, "velocity"),
        ({"effort": -1.0}, "effort"),
        ({"a": True}, "a"),
    ],
)
def test_link_rejects_bad_values(kwargs: dict[str, object], argument: str) -> None:
    base: dict[str, object] = {"a": 0.1, "alpha": 0.0, "d": 0.0, "name": "j"}
    base.update(kwargs)
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.DHLink(**base)  # type: ignore[arg-type]
    assert info.value.argument == argument
    assert str(info.value).startswith(argument)


def test_table_rejects_empty_and_unknown_convention() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="links"):
        ck.DHTable(())
    link = ck.DHLink(a=0.1, alpha=0.0, d=0.0, name="j")
    with pytest.raises(ck.InvalidArgumentError, match="convention"):
        ck.DHTable((link,), convention="craig")  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="links"):
        ck.DHTable(link)  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match=r"links\[1\]"):
        ck.DHTable((link, "x"))  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="distinct"):
        ck.DHTable((link, link))


@pytest.mark.parametrize(
    "matrix",
    [np.eye(3), np.full((4, 4), np.nan), np.diag([1.0, 1.0, -1.0, 1.0]), 2 * np.eye(4)],
)
def test_table_rejects_bad_base(matrix: np.ndarray) -> None:
    link = ck.DHLink(a=0.1, alpha=0.0, d=0.0, name="j")
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.DHTable((link,), base=matrix)
    assert info.value.argument == "base"


def test_table_defaults_and_read_only_transforms() -> None:
    table = ck.DHTable([ck.DHLink(a=0.1, alpha=0.0, d=0.0, name="j")])
    assert isinstance(table.links, tuple)
    np.testing.assert_array_equal(table.transform_dh0_to_base, np.eye(4))
    with pytest.raises(ValueError, match="read-only"):
        table.transform_tool_to_dhn[0, 0] = 2.0
    base = np.eye(4)
    base[0, 3] = 1.0
    table = ck.DHTable([ck.DHLink(a=0.1, alpha=0.0, d=0.0, name="j")], base=base)
    base[0, 3] = 5.0  # the table keeps its own copy
    assert table.transform_dh0_to_base[0, 3] == 1.0


def test_exact_right_angles() -> None:
    from cukekin.model._dh import exact_cos_sin

    assert exact_cos_sin(math.pi / 2) == (0.0, 1.0)
    assert exact_cos_sin(-math.pi / 2) == (0.0, -1.0)
    assert exact_cos_sin(math.pi) == (-1.0, 0.0)
    assert exact_cos_sin(0.3) == (math.cos(0.3), math.sin(0.3))


def test_cucumber_table_is_the_papers(arm: ck.CucumberArm) -> None:
    links = arm.dh.links
    assert [link.name for link in links] == ["waist", "shoulder", "elbow", "wrist"]
    np.testing.assert_array_equal([lk.alpha for lk in links], np.radians([90, 0, 0, -90]))
    assert [lk.d for lk in links] == [0.270, 0.0, 0.0, 0.0]
    assert [lk.a for lk in links] == [0.0, 0.2846, 0.433, 0.1676]
    np.testing.assert_allclose(np.degrees(arm.dh.lower), [-90, 0, -90, -90])
    np.testing.assert_allclose(np.degrees(arm.dh.upper), [90, 90, 0, 90])


def test_cucumber_arm_overrides() -> None:
    arm = ck.CucumberArm(l2=0.3, upper=(1.0, 1.0, 0.0, 1.0))
    assert arm.lengths[1] == 0.3 and arm.dh.links[1].a == 0.3
    assert arm.dh.upper[0] == 1.0
    with pytest.raises(ck.InvalidArgumentError, match="l3"):
        ck.CucumberArm(l3=-0.1)
    with pytest.raises(ck.ShapeError, match="lower"):
        ck.CucumberArm(lower=(0.0, 0.0))
    with pytest.raises(ck.InvalidArgumentError, match="lower"):
        ck.CucumberArm(lower=(2.0, 0.0, -1.0, -1.0))


def test_numeric_fields_are_keyword_only() -> None:
    """`DHLink(0.089159, 0, pi/2)` would silently read the textbook's d as alpha."""
    with pytest.raises(TypeError):
        ck.DHLink(0.089159, 0.0, math.pi / 2)  # type: ignore[call-arg]
    link = ck.DHLink(d=0.089159, a=0.0, alpha=math.pi / 2)
    assert (link.a, link.alpha, link.d) == (0.0, math.pi / 2, 0.089159)


def test_unnamed_links_get_distinct_names_by_place() -> None:
    unnamed = ck.DHLink(a=0.1, alpha=0.0, d=0.0)
    assert unnamed.name is None
    table = ck.DHTable([unnamed, unnamed, ck.DHLink(a=0.2, alpha=0.0, d=0.0, name="tip")])
    assert table.names == ("joint1", "joint2", "tip")
    assert ck.Arm(table).joint_names == ("joint1", "joint2", "tip")
    with pytest.raises(ck.InvalidArgumentError, match="distinct"):
        ck.DHTable([unnamed, ck.DHLink(a=0.1, alpha=0.0, d=0.0, name="joint1")])


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_one_link_rule_for_fk_and_urdf(convention: str) -> None:
    """The URDF's joint origins are the D-H matrices at q = 0 (one copy of the rule)."""
    from cukekin.model._urdf import joint_origins

    rng = np.random.default_rng(3)
    table = random_table(rng, 4, convention)
    origins = joint_origins(table)
    for i in range(1, table.n - 1 if convention == "standard" else table.n):
        k = i - 1 if convention == "standard" else i
        expected = table.link_transform(k, 0.0)
        np.testing.assert_allclose(origins[i], expected, atol=1e-15)


@pytest.mark.parametrize(
    ("i", "q", "argument"), [(1.0, 0.3, "i"), (4, 0.3, "i"), (-1, 0.3, "i"), (0, "0.3", "q")]
)
def test_link_transform_checks_its_arguments(i: object, q: object, argument: str) -> None:
    table = ck.CucumberArm().dh
    with pytest.raises(ck.InvalidArgumentError, match=rf"^{argument}: "):
        table.link_transform(i, q)  # type: ignore[arg-type]
    with pytest.raises(ck.NonFiniteError, match=r"^q: "):
        table.link_transform(0, math.nan)
