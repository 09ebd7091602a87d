"""URDF text checked before Pinocchio parses it: depth, axes, limits, mimic, the default tool."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from tests.robots import UR5_URDF, robot_file


def _joint(name: str, parent: str, child: str, axis: str = "0 0 1", limit: str = "") -> str:
    limits = limit or 'lower="-1" upper="1"'
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0.1 0 0.2"/><axis xyz="{axis}"/>'
        f'<limit {limits} effort="1" velocity="1"/></joint>'
    )


def _robot(*joints: str, links: int = 3) -> str:
    body = "".join(f'<link name="l{i}"/>' for i in range(links))
    return f'<robot name="r">{body}{"".join(joints)}</robot>'


def test_a_zero_axis_is_refused_naming_the_joint() -> None:
    urdf = _robot(_joint("j1", "l0", "l1"), _joint("bad", "l1", "l2", axis="0 0 0"))
    with pytest.raises(ck.InvalidArgumentError, match=r"'bad'.*nonzero") as info:
        ck.Arm.from_urdf(urdf, "l2")
    assert info.value.argument == "urdf"


@pytest.mark.parametrize("axis", ["1e-300 0 0", "0 3 4", "nan 0 1", "1 0"])
def test_an_axis_is_normalised_or_refused(axis: str) -> None:
    urdf = _robot(_joint("j1", "l0", "l1", axis=axis), links=2)
    if "nan" in axis or axis == "1 0":
        with pytest.raises(ck.InvalidArgumentError, match=r"'j1'"):
            ck.Arm.from_urdf(urdf, "l1")
        return
    arm = ck.Arm.from_urdf(urdf, "l1")
    values = np.array([float(v) for v in axis.split()])
    unit = values / np.abs(values).max()  # 1e-300 squared underflows
    unit /= np.linalg.norm(unit)
    rotation = arm.fk(np.array([0.7]))[:3, :3]
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(rotation @ unit, unit, atol=1e-15)  # turns about the axis
    assert abs(np.trace(rotation) - (1 + 2 * np.cos(0.7))) < 1e-14


def test_lower_above_upper_is_refused() -> None:
    urdf = _robot(_joint("j1", "l0", "l1", limit='lower="1" upper="-1"'), links=2)
    with pytest.raises(ck.InvalidArgumentError, match=r"'j1'.*lower <= upper") as info:
        ck.Arm.from_urdf(urdf, "l1")
    assert info.value.argument == "urdf"


MIMIC_URDF = _robot(
    _joint("j1", "l0", "l1"),
    _joint("j2", "l1", "l2").replace(
        "</joint>", '<mimic joint="j1" multiplier="2" offset="0.1"/></joint>'
    ),
    _joint("j3", "l2", "l3"),
    links=4,
)


def test_mimic_joints_are_honoured() -> None:
    arm = ck.Arm.from_urdf(MIMIC_URDF, "l3")
    assert arm.n == 2 and arm.joint_names == ("j1", "j3")
    free = ck.Arm.from_urdf(MIMIC_URDF.replace("<mimic", "<ignored"), "l3")
    assert free.n == 3
    q1, q3 = 0.3, -0.4
    np.testing.assert_allclose(
        arm.fk(np.array([q1, q3])), free.fk(np.array([q1, 2 * q1 + 0.1, q3])), atol=1e-14
    )
    # Pinocchio's own model of the arm agrees (it is built with mimic=True too).
    assert arm.model.nq == 2


def test_the_default_tool_frame_is_the_last_link_of_the_longest_chain() -> None:
    urdf = _robot(
        _joint("j1", "l0", "l1"), _joint("j2", "l1", "l2"), _joint("j3", "l0", "l3"), links=4
    )
    arm = ck.Arm.from_urdf(urdf)
    assert arm.tool_frame == "l2"
    assert "tool_frame='l2'" in repr(arm)
    ur5 = ck.Arm.from_urdf(robot_file(UR5_URDF))
    assert ur5.tool_frame == "ee_link" and "ee_link" in repr(ur5)
    table = ck.CucumberArm().dh
    assert ck.Arm.from_urdf(ck.to_urdf(table)).tool_frame == "tool"


def test_a_chain_at_the_depth_cap_loads() -> None:
    joints = [_joint(f"j{i}", f"l{i - 1}", f"l{i}") for i in range(1, ck.MAX_URDF_DEPTH + 1)]
    arm = ck.Arm.from_urdf(_robot(*joints, links=ck.MAX_URDF_DEPTH + 1))
    assert arm.n == ck.MAX_URDF_DEPTH and arm.tool_frame == f"l{ck.MAX_URDF_DEPTH}"


def test_a_4000_link_chain_is_refused_not_a_crash() -> None:
    # Pinocchio's recursive parser overflowed the stack on this (a SIGSEGV).
    code = textwrap.dedent(
        """
        import cukekin as ck
        links = "".join(f'<link name="l{i}"/>' for i in range(4001))
        joints = "".join(
            f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/>'
            f'<child link="l{i}"/><axis xyz="0 0 1"/>'
            f'<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
            for i in range(1, 4001)
        )
        try:
            ck.Arm.from_urdf(f'<robot name="deep">{links}{joints}</robot>', "l4000")
        except ck.InvalidArgumentError as exc:
            print(exc)
        """
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.startswith("urdf: expected a chain at most 1000 joints deep")


def test_what_is_not_xml_is_our_error() -> None:
    with pytest.raises(ck.CukekinError, match=r"not well-formed XML"):
        ck.Arm.from_urdf("<robot name='x'><link name='a'></robot>", "a")
    laughs = (
        '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">'
        + "".join(
            f'<!ENTITY {c} "{("&" + p + ";") * 10}">'
            for p, c in zip("abcdefg", "bcdefgh", strict=True)
        )
        + ']><robot name="&h;"><link name="l0"/></robot>'
    )
    with pytest.raises(ck.CukekinError):
        ck.Arm.from_urdf(laughs, "l0")


def test_pinocchio_itself_would_keep_the_bad_axis() -> None:
    # Why the check exists: Pinocchio's own normalisation underflows on a tiny axis.
    urdf = _robot(_joint("j1", "l0", "l1", axis="1e-300 0 0"), links=2)
    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    pin.forwardKinematics(model, data, np.array([0.7]))
    rotation = data.oMi[1].rotation
    assert not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-6)
