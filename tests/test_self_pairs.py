"""Self-collision pairs by sampling, as MoveIt's setup assistant finds them (issue 33 item 4).

On the Panda and the UR5 against the SRDFs example-robot-data ships; every pair the
sampling disables or keeps is checked against the checker or Pinocchio's own collisions.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from cukekin.collision._self_pairs import _sample
from cukekin.collision._srdf import disabled_pairs
from tests.collision_oracle import geometry_model

from .robots import robot_arm, robot_file

SRDFS = {"panda": "panda_description/srdf/panda.srdf", "ur5": "ur_description/srdf/ur5.srdf"}


def _share() -> Path:
    return robot_file("ur_description/urdf/ur5_robot.urdf").parents[4]


@pytest.fixture(scope="module")
def found() -> dict[str, ck.SelfCollisionPairs]:
    return {
        name: ck.self_collision_pairs(robot_arm(name), samples=10_000, package_dirs=[_share()])
        for name in SRDFS
    }


class _Hits:
    """Link pairs in collision by Pinocchio's computeCollisions over every tested shape pair."""

    def __init__(self, arm: ck.Arm) -> None:
        checker = ck.CollisionChecker(arm, ck.Scene(), package_dirs=[_share()])
        self.arm, self.shapes = arm, checker.shapes
        self.geometry = geometry_model(checker)
        self.data, self.geometry_data = arm.model.createData(), pin.GeometryData(self.geometry)

    def __call__(self, q: np.ndarray) -> set[frozenset[str]]:
        model, geometry, data = self.arm.model, self.geometry, self.geometry_data
        pin.computeCollisions(model, self.data, geometry, data, q, False)
        out = set()
        for pair, result in zip(geometry.collisionPairs, data.collisionResults, strict=True):
            if result.isCollision():
                out.add(frozenset((self.shapes[pair.first].link, self.shapes[pair.second].link)))
        return out


def test_the_panda_finds_every_pair_its_srdf_disables(
    found: dict[str, ck.SelfCollisionPairs],
) -> None:
    shipped = disabled_pairs(robot_file(SRDFS["panda"]))
    ours = found["panda"].pairs()
    assert shipped <= ours  # all 35 of the shipped pairs
    reasons = {p.reason for p in found["panda"].disabled}
    assert {"Adjacent", "Default", "Never"} <= reasons


def test_the_ur5_pairs_its_srdf_disables_but_sampling_keeps_do_collide(
    found: dict[str, ck.SelfCollisionPairs],
) -> None:
    arm = robot_arm("ur5")
    shipped = disabled_pairs(robot_file(SRDFS["ur5"]))
    result = found["ur5"]
    ours = result.pairs()
    assert len(shipped & ours) >= 7
    kept = shipped - ours  # MoveIt called them "Never"; here some sample has them touching
    checked = {frozenset(p) for p in result.checked}
    assert kept <= checked
    q = _sample(arm, result.samples, np.random.default_rng(result.seed))
    hits = _Hits(arm)
    for pair in kept:
        assert any(pair in hits(row) for row in q), sorted(pair)


@pytest.mark.parametrize("name", list(SRDFS))
def test_every_rule_holds(found: dict[str, ck.SelfCollisionPairs], name: str) -> None:
    arm = robot_arm(name)
    result = found[name]
    checker = ck.CollisionChecker(arm, ck.Scene(), package_dirs=[_share()])
    tested = {frozenset(p) for p in _shape_link_pairs(checker)}
    by_reason: dict[str, set[frozenset[str]]] = {}
    for pair in result.disabled:
        by_reason.setdefault(pair.reason, set()).add(frozenset((pair.link1, pair.link2)))
    links = {s.link for s in checker.shapes}
    every = {frozenset((a, b)) for a in links for b in links if a != b}
    assert by_reason["Adjacent"] == every - tested  # what the checker never tests
    assert every == result.pairs() | {frozenset(p) for p in result.checked}  # nothing lost
    default = np.clip(pin.neutral(arm.model), arm.lower, arm.upper)
    assert by_reason.get("Default", set()) == _Hits(arm)(default)
    # "Never": leaving those pairs out changes no sample's answer
    never = "".join(
        f'<disable_collisions link1="{p.link1}" link2="{p.link2}" reason="Never"/>'
        for p in result.disabled
        if p.reason == "Never"
    )
    fewer = ck.CollisionChecker(
        arm, ck.Scene(), package_dirs=[_share()], srdf=f"<robot>{never}</robot>"
    )
    q = _sample(arm, result.samples, np.random.default_rng(result.seed))
    np.testing.assert_array_equal(fewer.free(q), checker.free(q))


def _shape_link_pairs(checker: ck.CollisionChecker) -> set[tuple[str, str]]:
    shapes = {s.name: s.link for s in checker.shapes}
    return {(shapes[a], shapes[b]) for a, b in checker.self_pairs}


def test_the_srdf_is_read_back(found: dict[str, ck.SelfCollisionPairs], tmp_path: Path) -> None:
    result = found["panda"]
    text = result.to_srdf()
    assert text.startswith('<?xml version="1.0"?>\n<robot name="panda">')
    assert disabled_pairs(text) == result.pairs()
    path = result.save(tmp_path / "panda.srdf")
    assert disabled_pairs(path) == result.pairs()
    checker = ck.CollisionChecker(
        robot_arm("panda"), ck.Scene(), package_dirs=[_share()], srdf=path
    )
    left = {frozenset(p) for p in _shape_link_pairs(checker)}
    assert left == {frozenset(p) for p in result.checked}
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(ck.InvalidArgumentError, match=r"^path"):
        result.save(fifo)  # never opened for writing: it would block
    with pytest.raises(ck.InvalidArgumentError, match=r"^path"):
        result.save(tmp_path)


def test_seeded_and_the_same_every_time() -> None:
    arm = ck.CucumberArm()
    one = ck.self_collision_pairs(arm, samples=300, seed=4)
    assert one == ck.self_collision_pairs(arm, samples=300, seed=4)
    assert (one.samples, one.seed, one.robot) == (300, 4, "cucumber_arm")


def _swing_urdf(kind: str = "revolute") -> str:
    """A sphere swinging round a box that fills the half-space x < 0: in contact ~47 % of turns."""
    return (
        '<robot name="swing"><link name="base"><collision><origin xyz="-1 0 0"/><geometry>'
        '<box size="2 2 2"/></geometry></collision></link><link name="hub"/>'
        '<link name="bob"><collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.05"/>'
        "</geometry></collision></link>"
        f'<joint name="turn" type="{kind}"><parent link="base"/><child link="hub"/>'
        '<origin xyz="0 0 1.5"/><axis xyz="0 0 1"/>'
        '<limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/></joint>'
        '<joint name="lift" type="prismatic"><parent link="hub"/><child link="bob"/>'
        '<origin xyz="0 0 -0.5"/><axis xyz="0 0 1"/>'
        '<limit lower="0" upper="0.01" effort="1" velocity="1"/></joint></robot>'
    )


@pytest.mark.parametrize("kind", ["revolute", "continuous"])  # continuous: (cos, sin) in q
def test_always_and_checked_follow_the_fraction(kind: str) -> None:
    arm = ck.Arm.from_urdf(_swing_urdf(kind), tool_frame="bob")
    assert arm.n == (3 if kind == "continuous" else 2)
    often = ck.self_collision_pairs(arm, samples=2000, always_fraction=0.4)
    assert [(p.link1, p.link2, p.reason) for p in often.disabled] == [("base", "bob", "Always")]
    rarely = ck.self_collision_pairs(arm, samples=2000)  # 0.95: not always
    assert rarely.disabled == () and rarely.checked == (("base", "bob"),)


@pytest.mark.parametrize(
    ("arguments", "name"),
    [
        ({"samples": 0}, "samples"),
        ({"samples": -3}, "samples"),
        ({"samples": 1.5}, "samples"),
        ({"samples": True}, "samples"),
        ({"samples": 10**6 + 1}, "samples"),
        ({"seed": -1}, "seed"),
        ({"seed": "1"}, "seed"),
        ({"always_fraction": 0.0}, "always_fraction"),
        ({"always_fraction": 1.5}, "always_fraction"),
        ({"always_fraction": float("nan")}, "always_fraction"),
        ({"package_dirs": 3}, "package_dirs"),
    ],
)
def test_bad_arguments_are_refused(arguments: dict[str, Any], name: str) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=rf"^{name}"):
        ck.self_collision_pairs(ck.CucumberArm(), **arguments)


def test_not_an_arm_is_refused() -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm"):
        ck.self_collision_pairs("ur5")  # type: ignore[arg-type]


def test_a_locked_arm_and_a_bare_model() -> None:
    locked = robot_arm("panda").locked({"panda_finger_joint1": 0.04})
    result = ck.self_collision_pairs(locked, samples=500, package_dirs=[_share()])
    assert frozenset(("panda_leftfinger", "panda_rightfinger")) in result.pairs()
    bare = ck.Arm.from_model(pin.buildModelFromUrdf(str(robot_file(
        "ur_description/urdf/ur5_robot.urdf"))), "tool0")  # fmt: skip
    with pytest.raises(ck.InvalidArgumentError, match=r"^arm: .*names links"):
        ck.self_collision_pairs(bare, samples=300)  # its capsules belong to no link


@pytest.mark.parametrize(
    ("arguments", "name"),
    [
        (("a", "a", "Never"), "link2"),
        (("", "b", "Never"), "link1"),
        (("a", "b\x00", "Never"), "link2"),
        (("a", 3, "Never"), "link2"),
        (("a", "b", "Sometimes"), "reason"),
    ],
)
def test_a_disabled_pair_checks_itself(arguments: tuple[Any, ...], name: str) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=rf"^{name}"):
        ck.DisabledPair(*arguments)


def test_results_check_themselves() -> None:
    pair = ck.DisabledPair("a", "b", "Never")
    with pytest.raises(ck.InvalidArgumentError, match=r"^disabled"):
        ck.SelfCollisionPairs("r", [pair], (), 1, 0)  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match=r"^checked"):
        ck.SelfCollisionPairs("r", (pair,), (("a",),), 1, 0)  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match=r"^samples"):
        ck.SelfCollisionPairs("r", (pair,), (), -1, 0)
    with pytest.raises(ck.InvalidArgumentError, match=r"^robot"):
        ck.SelfCollisionPairs("", (pair,), (), 1, 0)
    odd = ck.SelfCollisionPairs('r"<&>', (ck.DisabledPair("a&<", 'b"', "Never"),), (), 1, 0)
    assert disabled_pairs(odd.to_srdf()) == {frozenset(("a&<", 'b"'))}  # escaped, read back


@pytest.mark.parametrize(
    ("disabled", "checked", "found"),
    [
        ((), (("a", "a"),), "two different links"),  # a link with itself was accepted
        ((), (("a", "b"), ("a", "b")), "twice"),
        ((), (("a", "b"), ("b", "a")), "twice"),
        ((("a", "b", "Never"),), (("b", "a"),), "disabled pair too"),
        ((("a", "b", "Never"), ("a", "b", "Always")), (), "twice"),
        ((("a", "b", "Never"), ("b", "a", "Never")), (), "twice"),
    ],
)
def test_a_result_holds_each_pair_once(
    disabled: tuple[tuple[str, str, str], ...], checked: tuple[tuple[str, str], ...], found: str
) -> None:
    pairs = tuple(ck.DisabledPair(*p) for p in disabled)  # type: ignore[arg-type]
    name = "disabled" if len(disabled) > 1 else "checked"
    with pytest.raises(ck.InvalidArgumentError, match=rf"^{name}: .*{found}"):
        ck.SelfCollisionPairs("r", pairs, checked, 1, 0)


def test_distinct_pairs_of_shared_links_are_kept() -> None:
    disabled = (ck.DisabledPair("a", "b", "Never"), ck.DisabledPair("a", "c", "Adjacent"))
    result = ck.SelfCollisionPairs("r", disabled, (("b", "c"), ("c", "d")), 1, 0)
    assert result.pairs() == {frozenset("ab"), frozenset("ac")}
    assert disabled_pairs(result.to_srdf()) == result.pairs()


@pytest.mark.parametrize("robot", ["panda", "ur5"])
def test_the_compiled_per_pair_test_equals_pinocchio_pair_by_pair(robot: str) -> None:
    arm = robot_arm(robot)
    checker = ck.CollisionChecker(arm, ck.Scene(), package_dirs=[_share()])
    geometry = geometry_model(checker)
    data, geometry_data = arm.model.createData(), pin.GeometryData(geometry)
    q = _sample(arm, 300, np.random.default_rng(7))
    flags = np.empty((q.shape[0], checker._core.pair_count), dtype=np.uint8)
    checker._core.self_hits(q, flags)
    assert len(geometry.collisionPairs) == checker._core.pair_count
    assert 0 < flags.sum() < flags.size  # some pairs touch, most do not: the test can fail
    for row, values in enumerate(q):
        pin.computeCollisions(arm.model, data, geometry, geometry_data, values, False)
        expected = [r.isCollision() for r in geometry_data.collisionResults]
        assert flags[row].astype(bool).tolist() == expected
