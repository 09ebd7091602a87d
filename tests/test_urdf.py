"""URDF from D-H: loads everywhere, full precision, committed file up to date."""

from __future__ import annotations

import io
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy
from hypothesis import given
from hypothesis import strategies as st

import cukekin as ck
from tests.reference import dh_product, random_table

ROOT = Path(__file__).resolve().parents[1]


def test_committed_urdf_is_what_the_generator_makes(arm: ck.CucumberArm) -> None:
    committed = (ROOT / "urdf" / "cucumber_arm.urdf").read_text()
    assert committed == arm.urdf, "run `make urdf` and commit urdf/cucumber_arm.urdf"


def test_structure_limits_and_tool_frame(arm: ck.CucumberArm) -> None:
    root = ET.fromstring(arm.urdf)
    joints = root.findall("joint")
    revolute = [j for j in joints if j.get("type") == "revolute"]
    assert [j.get("name") for j in revolute] == ["waist", "shoulder", "elbow", "wrist"]
    for joint, lo, hi in zip(revolute, arm.dh.lower, arm.dh.upper, strict=True):
        limit = joint.find("limit")
        assert limit is not None
        assert float(limit.get("lower", "nan")) == lo and float(limit.get("upper", "nan")) == hi
        assert float(limit.get("velocity", "0")) > 0 and float(limit.get("effort", "0")) > 0
    fixed = [j for j in joints if j.get("type") == "fixed"]
    assert len(fixed) == 1 and fixed[0].find("child").get("link") == "tool"  # type: ignore[union-attr]
    links = {link.get("name"): link for link in root.findall("link")}
    assert list(links) == ["base_link", "link1", "link2", "link3", "link4", "tool"]
    for name in ("link1", "link2", "link3", "link4"):
        assert links[name].find("visual/geometry") is not None
        assert links[name].find("collision/geometry") is not None
        mass = float(links[name].find("inertial/mass").get("value"))  # type: ignore[union-attr,arg-type]
        assert mass > 0
    # KDL (robot_state_publisher) warns about a root link with an inertia.
    assert links["base_link"].find("inertial") is None
    assert links["base_link"].find("collision/geometry") is not None
    assert len(links["tool"]) == 0  # a massless frame
    compiler = root.find("mujoco/compiler")
    assert compiler is not None and compiler.get("fusestatic") == "false"


def test_numbers_in_full_precision_and_plain(arm: ck.CucumberArm) -> None:
    assert "np.float64" not in arm.urdf
    assert repr(0.2846) in arm.urdf and repr(math.pi / 2) in arm.urdf
    for number in re.findall(r'"([-0-9.e ]+)"', arm.urdf):
        for token in number.split():
            float(token)


def test_pinocchio_and_yourdfpy_load_it(arm: ck.CucumberArm) -> None:
    model = pin.buildModelFromXML(arm.urdf)
    assert model.nq == 4 and model.existFrame("tool")
    robot = yourdfpy.URDF.load(
        io.StringIO(arm.urdf), load_meshes=False, build_collision_scene_graph=False
    )
    assert robot.num_actuated_joints == 4


@given(st.integers(1, 7), st.sampled_from(["standard", "modified"]), st.integers(0, 2**32 - 1))
def test_any_table_round_trips_through_urdf(n: int, convention: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    table = random_table(rng, n, convention)
    model = pin.buildModelFromXML(ck.to_urdf(table, name="random"))
    data = model.createData()
    frame = model.getFrameId("tool")
    for _ in range(3):
        q = rng.uniform(-3, 3, n)
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(data.oMf[frame].homogeneous, dh_product(table, q), atol=1e-12)


def test_bad_input() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="table"):
        ck.to_urdf("not a table")  # type: ignore[arg-type]
    table = ck.DHTable([ck.DHLink(a=0.1, alpha=0.0, d=0.0, name="j")])
    with pytest.raises(ck.InvalidArgumentError, match="name"):
        ck.to_urdf(table, name="")
    clash = ck.DHTable([ck.DHLink(a=0.1, alpha=0.0, d=0.0, name="tool")])
    with pytest.raises(ck.InvalidArgumentError, match="joint names"):
        ck.to_urdf(clash)
