"""A real robot's published D-H table against example-robot-data's URDF of it.

Universal Robots publishes the UR5's standard D-H parameters (d1 = 0.089159,
a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823; alpha =
pi/2, 0, 0, pi/2, -pi/2, 0). The ROS-Industrial URDF that example-robot-data
ships puts the D-H base frame at its link ``base``, which is ``base_link``
turned by pi about z, and the D-H tool frame at ``tool0``. So the documented
fixed base transform is Rz(pi), and FK(base_link -> tool0) must agree.
The URDF prints pi/2 as 1.57079632679 (12 digits, 5e-12 rad short), which
bounds the agreement to ~1e-11 m; hence the tolerance of 1e-10.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cukekin as ck
from tests.robots import robot_arm, ur5_model

UR5_DH = (  # (a, alpha, d)
    (0.0, math.pi / 2, 0.089159),
    (-0.425, 0.0, 0.0),
    (-0.39225, 0.0, 0.0),
    (0.0, math.pi / 2, 0.10915),
    (0.0, -math.pi / 2, 0.09465),
    (0.0, 0.0, 0.0823),
)


@pytest.fixture(scope="module")
def ur5() -> tuple[ck.Arm, object]:
    base = np.eye(4)
    base[:2, :2] = [[-1.0, 0.0], [0.0, -1.0]]  # Rz(pi)
    table = ck.DHTable(
        tuple(
            ck.DHLink(
                a=a, alpha=alpha, d=d, lower=-2 * math.pi, upper=2 * math.pi, name=f"j{i + 1}"
            )
            for i, (a, alpha, d) in enumerate(UR5_DH)
        ),
        base=base,
    )
    return ck.Arm(table, name="ur5_dh"), ur5_model()


@given(st.lists(st.floats(-math.pi, math.pi), min_size=6, max_size=6))
def test_ur5_dh_matches_example_robot_data(ur5: tuple[ck.Arm, object], q_list: list[float]) -> None:
    arm, model = ur5
    q = np.array(q_list)
    data = model.createData()  # type: ignore[attr-defined]
    pin.framesForwardKinematics(model, data, q)
    tool0 = data.oMf[model.getFrameId("tool0")].homogeneous  # type: ignore[attr-defined]
    np.testing.assert_allclose(arm.fk(q), tool0, atol=1e-10)
    np.testing.assert_allclose(arm.fk(q[None])[0], tool0, atol=1e-10)


@given(st.lists(st.floats(-math.pi, math.pi), min_size=6, max_size=6))
def test_ur5_urdf_arm_matches_its_dh_table(ur5: tuple[ck.Arm, object], q_list: list[float]) -> None:
    arm, _ = ur5
    urdf_arm = robot_arm("ur5")
    q = np.array(q_list)
    np.testing.assert_allclose(urdf_arm.fk(q), arm.fk(q), atol=1e-10)
    np.testing.assert_allclose(urdf_arm.fk(q[None]), arm.fk(q[None]), atol=1e-10)
    np.testing.assert_allclose(urdf_arm.jacobian(q[None]), arm.jacobian(q[None]), atol=1e-10)
