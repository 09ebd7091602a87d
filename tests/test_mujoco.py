"""The generated URDF in MuJoCo: the tool frame kept, its pose equal to ``fk``, no contacts."""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from tests.reference import random_table


def load(urdf: str) -> tuple[Any, Any]:
    model = mujoco.MjModel.from_xml_string(urdf)
    return model, mujoco.MjData(model)


def tool_pose(model: Any, data: Any, q: np.ndarray) -> np.ndarray:
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "tool")
    pose = np.eye(4)
    pose[:3, :3] = data.xmat[body].reshape(3, 3)
    pose[:3, 3] = data.xpos[body]
    return pose


def test_mujoco_keeps_every_link_and_the_tool_frame(arm: ck.CucumberArm) -> None:
    model, _ = load(arm.urdf)
    bodies = [model.body(i).name for i in range(model.nbody)]
    assert bodies == ["world", "base_link", "link1", "link2", "link3", "link4", "tool"]
    joints = [model.joint(i).name for i in range(model.njnt)]
    assert joints == list(arm.joint_names)
    np.testing.assert_array_equal(model.jnt_range, np.column_stack([arm.lower, arm.upper]))


@settings(deadline=None, max_examples=50)
@given(st.integers(0, 2**32 - 1))
def test_tool_pose_is_fk_and_nothing_touches(arm: ck.CucumberArm, seed: int) -> None:
    model, data = load(arm.urdf)
    q = np.random.default_rng(seed).uniform(arm.lower, arm.upper)
    np.testing.assert_allclose(tool_pose(model, data, q), arm.fk(q), atol=1e-12)
    # The base clears link 1 and the links clear each other inside the limits.
    assert data.ncon == 0


@settings(deadline=None, max_examples=25)
@given(st.integers(1, 6), st.sampled_from(["standard", "modified"]), st.integers(0, 2**32 - 1))
def test_any_table_keeps_its_tool_pose(n: int, convention: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    arm = ck.Arm(random_table(rng, n, convention))
    model, data = load(arm.urdf)
    q = rng.uniform(arm.lower, arm.upper)
    np.testing.assert_allclose(tool_pose(model, data, q), arm.fk(q), atol=1e-12)
