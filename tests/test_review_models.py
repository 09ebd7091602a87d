"""The outside review's items on arm models and IK (round R1): each refused or fixed."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from cukekin.model._dh_json import dh_table_to_dict
from cukekin.model._numeric_ik import MAX_IK_JOINTS, MAX_IK_TOLERANCE
from tests.robots import UR5_URDF, robot_file, ur5_model


def _chain(n: int, velocity: str = "1") -> str:
    """URDF text of a chain of ``n`` revolute joints about z, 0.1 m apart."""
    links = "".join(f'<link name="l{i}"/>' for i in range(n + 1))
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        '<origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>'
        f'<limit lower="-1" upper="1" velocity="{velocity}" effort="1"/></joint>'
        for i in range(n)
    )
    return f'<robot name="chain">{links}{joints}</robot>'


# 1. A URDF whose <mimic> Pinocchio refuses loads without mimic, with a warning.

_MIMIC_ROBOTS = [
    "talos_data/robots/talos_full_v2.urdf",
    "romeo_description/urdf/romeo.urdf",
    "alex_description/urdf/alex_psyonic_hands.urdf",
]


@pytest.mark.parametrize("path", _MIMIC_ROBOTS)
def test_a_robot_whose_mimic_pinocchio_refuses_loads_without_mimic(path: str) -> None:
    with pytest.warns(UserWarning, match="mimic") as caught:
        arm = ck.Arm.from_urdf(robot_file(path))
    reference = pin.buildModelFromUrdf(str(robot_file(path)))
    assert arm.n == reference.nq  # the mimic joints are free coordinates
    named = str(caught[0].message)
    mimic_joint = next(j.name for j in _mimic_elements(robot_file(path)))
    assert mimic_joint in named
    q = np.clip(np.full(arm.n, 0.1), arm.lower, arm.upper)
    data = reference.createData()
    pin.framesForwardKinematics(reference, data, q)
    expected = data.oMf[reference.getFrameId(arm.tool_frame)].homogeneous
    np.testing.assert_allclose(arm.fk(q), expected, atol=1e-12)


class _Named:
    def __init__(self, name: str) -> None:
        self.name = name


def _mimic_elements(path: Path) -> list[_Named]:
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    return [_Named(j.get("name", "")) for j in root.iter("joint") if j.find("mimic") is not None]


def test_an_honoured_mimic_still_takes_no_coordinate() -> None:
    urdf = _chain(2).replace(
        '<joint name="j1" type="revolute">',
        '<joint name="j1" type="revolute"><mimic joint="j0" multiplier="1"/>',
    )
    arm = ck.Arm.from_urdf(urdf)
    assert arm.n == 1


# 2. The numerical IK refuses arms over MAX_IK_JOINTS coordinates.


def test_the_numerical_ik_refuses_a_huge_chain() -> None:
    arm = ck.Arm.from_urdf(_chain(MAX_IK_JOINTS + 1))
    with pytest.raises(ck.InvalidArgumentError, match=str(MAX_IK_JOINTS)) as info:
        arm.ik([0.1, 0.1, 0.0])
    assert info.value.argument == "arm"
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.solve_ik(arm, [0.1, 0.1, 0.0])
    assert info.value.argument == "arm"


# 3. A link and a joint of one name: the link's (BODY) frame.


def test_a_link_and_a_joint_of_one_name_take_the_link_frame() -> None:
    urdf = (
        '<robot name="r"><link name="a"/><link name="x"/><joint name="x" type="revolute">'
        '<parent link="a"/><child link="x"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>'
    )
    arm = ck.Arm.from_urdf(urdf)
    assert arm.model.frames[arm.tool_frame_id].type == pin.FrameType.BODY
    assert arm.fk([0.3]).shape == (4, 4)


# 4. Absurd weights and tolerances.


@pytest.mark.parametrize(
    "weights", [[1e-300] * 6, [1e7] * 6, [1, 1, 1, 1, 1, 1e-9]], ids=["tiny", "huge", "ratio"]
)
def test_absurd_weights_are_refused(weights: list[float]) -> None:
    ur5 = ck.Arm.from_urdf(robot_file(UR5_URDF), tool_frame="tool0")
    with pytest.raises(ck.InvalidArgumentError) as info:
        ur5.ik([0.9, 0.9, 0.9], weights=weights)
    assert info.value.argument == "weights"


def test_a_tolerance_over_the_cap_is_refused() -> None:
    ur5 = ck.Arm.from_urdf(robot_file(UR5_URDF), tool_frame="tool0")
    with pytest.raises(ck.InvalidArgumentError) as info:
        ur5.ik([0.3, 0.2, 0.4], tolerance=1e300)
    assert info.value.argument == "tolerance"
    ur5.ik([0.3, 0.2, 0.4], tolerance=MAX_IK_TOLERANCE, weights=[1, 1, 1, 0, 0, 0])


# 5. Parsing happens on a big stack, whatever the caller's.


def test_a_deep_chain_parses_on_a_thread_with_a_small_stack() -> None:
    code = textwrap.dedent(
        """
        import threading, cukekin as ck
        from tests.test_review_models import _chain
        text = _chain(600)
        out = []
        def run():
            out.append(ck.Arm.from_urdf(text).n)
        threading.stack_size(1 << 20)
        t = threading.Thread(target=run)
        t.start(); t.join()
        assert threading.stack_size() == 1 << 20
        print("n", out[0])
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=str(Path(__file__).parent.parent),
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert "n 600" in done.stdout


# 6. from_model refuses bad joint values, naming the joint.


def _edited(edit: str) -> Any:
    model: Any = ur5_model()
    j = 2
    if edit == "nan placement":
        placement = model.jointPlacements[j]
        placement.translation = np.array([np.nan, 0.0, 0.0])
        model.jointPlacements[j] = placement
    elif edit == "lower > upper":
        model.lowerPositionLimit[1] = 2.0
        model.upperPositionLimit[1] = 1.0
    elif edit == "negative velocity":
        model.velocityLimit[1] = -1.0
    else:
        placement = model.jointPlacements[j]
        placement.rotation = np.diag([2.0, 1.0, 1.0])
        model.jointPlacements[j] = placement
    return model


@pytest.mark.parametrize(
    "edit", ["nan placement", "lower > upper", "negative velocity", "non-rigid rotation"]
)
def test_from_model_refuses_bad_joint_values(edit: str) -> None:
    model = _edited(edit)
    with pytest.raises(ck.InvalidArgumentError, match="joint") as info:
        ck.Arm.from_model(model, "tool0")
    assert info.value.argument == "model"
    assert "shoulder_lift_joint" in str(info.value)


# 7. The D-H JSON loader and the URDF reader refuse hostile files.


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "arm.json"
    path.write_text(text)
    return path


def test_deeply_nested_json_is_refused(tmp_path: Path) -> None:
    path = _write(tmp_path, "[" * 100000 + "]" * 100000)
    with pytest.raises(ck.InvalidArgumentError, match="nested"):
        ck.Arm.from_dh_json(path)


def test_a_huge_integer_in_json_is_refused(tmp_path: Path) -> None:
    path = _write(tmp_path, '{"version": ' + "9" * 5000 + "}")
    with pytest.raises(ck.InvalidArgumentError):
        ck.Arm.from_dh_json(path)


def test_a_link_without_a_is_refused(tmp_path: Path) -> None:
    table = dh_table_to_dict(ck.CucumberArm().dh)
    del table["links"][0]["a"]
    path = _write(tmp_path, json.dumps(table))
    with pytest.raises(ck.InvalidArgumentError, match="'a'") as info:
        ck.Arm.from_dh_json(path)
    assert info.value.argument == "links[0]"


def test_a_path_with_nul_is_refused() -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.Arm.from_dh_json("a\x00b")
    assert info.value.argument == "path"
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.Arm.from_urdf("a\x00b")
    assert info.value.argument == "urdf"


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="no /dev/zero")
def test_an_endless_file_is_refused_not_read_forever() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="at most") as info:
        ck.Arm.from_urdf("/dev/zero")
    assert info.value.argument == "urdf"
    with pytest.raises(ck.InvalidArgumentError, match="at most") as info:
        ck.Arm.from_dh_json("/dev/zero")
    assert info.value.argument == "path"


# 8. D-H base and tool translations are range-checked.


@pytest.mark.parametrize("attr", ["base", "tool"])
def test_a_huge_base_or_tool_translation_is_refused(attr: str) -> None:
    transform = np.eye(4)
    transform[0, 3] = 1e300
    with pytest.raises(ck.InvalidArgumentError) as info:
        options: dict[str, Any] = {attr: transform}
        ck.DHTable(ck.CucumberArm().dh.links, **options)
    assert info.value.argument == attr


# 9. URDF velocity="0" is no limit.


def test_a_zero_urdf_velocity_is_no_limit() -> None:
    arm = ck.Arm.from_urdf(_chain(2, velocity="0"))
    assert np.isinf(arm.velocity_limit).all()


# 10. A q_near outside the limits is a start, as documented.


def test_q_near_outside_the_limits_is_a_start() -> None:
    assert "JointLimitError" not in (ck.solve_ik.__doc__ or "")
    ur5 = ck.Arm.from_urdf(robot_file(UR5_URDF), tool_frame="tool0")
    q = np.clip(np.full(ur5.n, 0.3), ur5.lower, ur5.upper)
    target = ur5.fk(q)[:3, 3]
    outside = ur5.upper + 0.5
    if np.isinf(outside).all():
        pytest.skip("the UR5 has no finite limit")
    solution = ck.solve_ik(ur5, target, q_near=np.where(np.isfinite(outside), outside, 0.0))
    assert solution.all_ok
