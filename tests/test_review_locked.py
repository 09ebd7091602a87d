"""The review of locked joints and sampled self pairs: each defect found, fixed and kept fixed."""

from __future__ import annotations

import os
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from cukekin.collision._self_pairs import _sample, _uniform
from cukekin.collision._srdf import disabled_pairs

from .robots import robot_arm, robot_file


def test_a_ur5_with_transmissions_locks_its_joint() -> None:
    # The UR5's <transmission> elements hold <joint name=...> of their own: they hid the real
    # joint, which stayed moving (n 6, five names, the FK of a 6-vector).
    ur5 = robot_arm("ur5")
    assert ET.fromstring(ur5.urdf).find("transmission/joint") is not None
    locked = ck.LockedArm(ur5, {"shoulder_pan_joint": 0.7})
    assert locked.n == 5
    assert locked.joint_names == ur5.joint_names[1:]
    q = np.array([-0.4, 0.3, -0.2, 0.5, 0.1])
    np.testing.assert_allclose(locked.fk(q), ur5.fk(locked.parent_q(q)), atol=1e-12)
    reduced = pin.buildReducedModel(
        ur5.model, [ur5.model.getJointId("shoulder_pan_joint")],
        np.array([0.7, 0, 0, 0, 0, 0]),
    )  # fmt: skip
    data = reduced.createData()
    pin.framesForwardKinematics(reduced, data, q)
    expected = data.oMf[reduced.getFrameId("tool0")].homogeneous
    np.testing.assert_allclose(locked.fk(q), expected, atol=1e-12)


def test_a_locked_primary_of_a_parent_loaded_without_mimic() -> None:
    # Romeo's <mimic> is refused by Pinocchio: its finger joints are free coordinates of the
    # parent. Locking their primary fixes them too; joint_names kept listing them (54 names
    # for 43 joints) and parent_q left them at 0 (the parent's FK then differed).
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        arm = ck.Arm.from_urdf(robot_file("romeo_description/urdf/romeo.urdf"))
        locked = ck.LockedArm(arm, {"LHand": 0.5})
    root = ET.fromstring(arm.urdf)
    followers = {
        j.get("name") for j in root.findall("joint") if j.find("mimic[@joint='LHand']") is not None
    }
    assert followers and followers <= set(arm.joint_names)
    assert len(locked.joint_names) == locked.n
    assert not followers & set(locked.joint_names)
    q = np.clip(np.full(locked.n, 0.05), locked.lower, locked.upper)
    np.testing.assert_allclose(locked.fk(q), arm.fk(locked.parent_q(q)), atol=1e-12)


def test_an_int_past_float_range_is_refused_as_ours() -> None:
    # float(10**400) raised a bare OverflowError.
    with pytest.raises(ck.InvalidArgumentError, match=r"^joints: .*float range"):
        ck.CucumberArm().locked({"waist": 10**400})


@pytest.mark.parametrize("name", ["a\ud800", "a\ufffe", "\uffff"])
def test_a_link_name_no_xml_can_hold_is_refused(name: str) -> None:
    # A lone surrogate or U+FFFE/U+FFFF was taken: to_srdf then wrote text its own reader
    # refused, and save failed naming ``path``.
    with pytest.raises(ck.InvalidArgumentError, match=r"^link1"):
        ck.DisabledPair(name, "b", "Never")
    with pytest.raises(ck.InvalidArgumentError, match=r"^robot"):
        ck.SelfCollisionPairs(name, (), (), 0, 0)
    fine = ck.SelfCollisionPairs("r", (ck.DisabledPair("ünï 𝄞\x7f", "b", "Never"),), (), 0, 0)
    assert disabled_pairs(fine.to_srdf()) == fine.pairs()


def _two_boxes(robot: str, link: str) -> str:
    box = '<collision><geometry><box size="0.05 0.05 0.12"/></geometry></collision>'
    joint = (
        '<joint name="{0}" type="revolute"><parent link="{1}"/><child link="{2}"/>'
        '<origin xyz="0 0 0.12"/><axis xyz="0 1 0"/>'
        '<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>'
    )
    links = "".join(f'<link name="{n}">{box}</link>' for n in ("b", link, "d"))
    joints = joint.format("j", "b", link) + joint.format("k", link, "d")
    return f'<robot name="{robot}">{links}{joints}</robot>'


def test_an_empty_robot_name_gets_its_pairs() -> None:
    # <robot name=""> (Pinocchio loads it) failed with "robot: expected a link name".
    found = ck.self_collision_pairs(ck.Arm.from_urdf(_two_boxes("", "c")), samples=50)
    assert found.robot == "robot"
    assert disabled_pairs(found.to_srdf()) == found.pairs()


def test_a_link_name_no_srdf_holds_names_the_arm() -> None:
    # A tab in a link name failed naming "link2", no argument of self_collision_pairs.
    arm = ck.Arm.from_urdf(_two_boxes("r", "c&#9;"))
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm: .*link name"):
        ck.self_collision_pairs(arm, samples=50)


class _BytesPath(os.PathLike[bytes]):
    def __init__(self, path: bytes) -> None:
        self.path = path

    def __fspath__(self) -> bytes:
        return self.path


def test_saving_to_a_path_of_bytes_is_refused_as_ours(tmp_path: Path) -> None:
    # An os.PathLike whose __fspath__ gives bytes leaked a bare TypeError from tempfile.
    found = ck.SelfCollisionPairs("r", (ck.DisabledPair("a", "b", "Never"),), (), 0, 0)
    target = _BytesPath(os.fsencode(tmp_path / "x.srdf"))
    with pytest.raises(ck.InvalidArgumentError, match=r"^path: .*a str path"):
        found.save(target)  # type: ignore[arg-type]
    assert not list(tmp_path.iterdir())


def _refused_mimic(extra: str) -> str:
    """A URDF whose <mimic> Pinocchio refuses: ja mimics jz, on a branch before jz's."""
    joint = (
        '<joint name="{0}" type="revolute"><parent link="base"/><child link="{1}"/>'
        '<origin xyz="0 0.1 0"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/>{2}</joint>'
    )
    mimic = '<mimic joint="jz" multiplier="2" offset="0.1"/>'
    links = '<link name="base"/><link name="a"/><link name="z"/>'
    joints = joint.format("ja", "a", mimic) + joint.format("jz", "z", "")
    if extra:
        links += '<link name="m"/>'
        joints += joint.format("jm", "m", "")
    return f'<robot name="r">{links}{joints}</robot>'


def test_locking_a_refused_mimics_primary_checks_what_follows() -> None:
    # Loaded without mimic, ja is a free coordinate: locking jz held ja too, and left no
    # joint ("model: expected a model with a moving joint"), or held ja outside its limits.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        alone = ck.Arm.from_urdf(_refused_mimic(""), tool_frame="z")
        three = ck.Arm.from_urdf(_refused_mimic("jm"), tool_frame="z")
        assert alone.joint_names == ("ja", "jz")
        with pytest.raises(ck.InvalidArgumentError, match=r"^joints: .*at least one joint left"):
            alone.locked({"jz": 0.2})
        with pytest.raises(ck.JointLimitError, match=r"^joints: joint 'ja'"):
            three.locked({"jz": 0.5})  # ja = 2 * 0.5 + 0.1 = 1.1 > 1
        locked = ck.LockedArm(three, {"jz": 0.2})
    assert locked.joint_names == ("jm",)
    values = dict(zip(three.joint_names, locked.parent_q(np.array([0.3])).tolist(), strict=True))
    assert values == pytest.approx({"ja": 0.5, "jz": 0.2, "jm": 0.3})


_CONTINUOUS = (
    '<robot name="r"><link name="b"/><link name="c"/><link name="d"/><link name="e"/>'
    '<joint name="j" type="continuous"><parent link="b"/><child link="c"/>'
    '<axis xyz="0 0.6 0.8"/><origin xyz="0 0 0.1"/></joint>'
    '<joint name="k" type="revolute"><parent link="c"/><child link="d"/><axis xyz="1 0 0"/>'
    '<origin xyz="0.1 0 0.1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    '<joint name="p" type="prismatic"><parent link="b"/><child link="e"/><axis xyz="1 0 0"/>'
    '<limit lower="-1e308" upper="1e308" effort="1" velocity="1"/>'
    '<mimic joint="k" multiplier="1e308" offset="1e308"/></joint></robot>'
)


@pytest.mark.parametrize("angle", [1e155, 1e200, 1.7e308, -1e300])
def test_a_continuous_joint_locked_at_a_huge_angle(angle: float) -> None:
    # angle * axis overflowed exp3's norm: a NaN <origin>, and Pinocchio's "could not load
    # the URDF" (no argument named, its parser's errors on stderr).
    arm = ck.Arm.from_urdf(_CONTINUOUS, tool_frame="d")
    locked = ck.LockedArm(arm, {"j": angle})
    q = np.array([0.2])
    np.testing.assert_allclose(locked.fk(q), arm.fk(locked.parent_q(q)), atol=1e-12)


def test_a_mimic_value_past_float_range_is_refused() -> None:
    arm = ck.Arm.from_urdf(_CONTINUOUS, tool_frame="d")
    with pytest.raises(ck.NonFiniteError, match=r"^joints: .*mimic joint 'p'"):
        arm.locked({"k": 1.0})  # p = 1e308 * 1.0 + 1e308: inf
    assert ck.LockedArm(arm, {"k": 1e-300}).n == 2


def test_sampling_a_joint_range_past_float_range() -> None:
    # A prismatic joint within +-1e308: numpy's uniform raised a bare OverflowError
    # ("Range exceeds valid bounds").
    box = '<collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>'
    text = (
        f'<robot name="r"><link name="b">{box}</link><link name="c">{box}</link>'
        f'<link name="d">{box}</link><joint name="p" type="prismatic"><parent link="b"/>'
        '<child link="c"/><axis xyz="1 0 0"/>'
        '<limit lower="-1e308" upper="1e308" effort="1" velocity="1"/></joint>'
        '<joint name="k" type="revolute"><parent link="c"/><child link="d"/>'
        '<axis xyz="0 0 1"/><origin xyz="0.2 0 0"/>'
        '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>'
    )
    arm = ck.Arm.from_urdf(text)
    drawn = _sample(arm, 2000, np.random.default_rng(0))
    assert np.isfinite(drawn).all() and (drawn >= arm.lower).all() and (drawn <= arm.upper).all()
    assert drawn[:, 0].max() > 1e307 and drawn[:, 0].min() < -1e307
    found = ck.self_collision_pairs(arm, samples=200)
    assert found.samples == 200
    # where the range fits, the draws are numpy's own (the same seed, the same pairs as before)
    low, high = np.array([-2.9, 0.0]), np.array([2.9, 0.04])
    expected = np.random.default_rng(5).uniform(low, high, (100, 2))
    np.testing.assert_array_equal(_uniform(np.random.default_rng(5), low, high, 100), expected)


def test_locking_the_refused_mimic_keeps_the_others_free_coordinates() -> None:
    # The parent was loaded without mimic (ja's refused): with ja locked Pinocchio took jc's
    # <mimic> and dropped jc from q, while joint_names and parent_q kept it (FK off 0.19 m).
    joint = (
        '<joint name="{0}" type="revolute"><parent link="{1}"/><child link="{2}"/>'
        '<origin xyz="0 0.1 0.1"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/>{3}</joint>'
    )
    text = (
        '<robot name="r"><link name="base"/><link name="a"/><link name="z"/><link name="b"/>'
        '<link name="c"/>'
        + joint.format("ja", "base", "a", '<mimic joint="jz" multiplier="0.5"/>')
        + joint.format("jz", "base", "z", "")
        + joint.format("jb", "z", "b", "")
        + joint.format("jc", "b", "c", '<mimic joint="jb" multiplier="0.5" offset="0.1"/>')
        + "</robot>"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        arm = ck.Arm.from_urdf(text, tool_frame="c")
    assert arm.joint_names == ("ja", "jz", "jb", "jc")  # every one a coordinate
    locked = ck.LockedArm(arm, {"ja": 0.2})
    assert locked.joint_names == ("jz", "jb", "jc") and locked.n == 3
    q = np.array([0.3, -0.4, 0.5])
    np.testing.assert_allclose(locked.fk(q), arm.fk(locked.parent_q(q)), atol=1e-12)


def test_a_reduction_that_misses_its_joint_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    # The guard behind the transmission defect: a reduced URDF that leaves the joint moving
    # is an error, not an arm whose joint_names and q disagree.
    from cukekin.model import _locked

    monkeypatch.setattr(_locked, "locked_urdf", lambda urdf, values, keep_mimic=True: urdf)
    with pytest.raises(ck.CukekinError, match=r"left the joints .* moving"):
        ck.LockedArm(ck.CucumberArm(), {"waist": 0.0})
