"""A URDF's collision meshes: example-robot-data's UR5 and Panda against Pinocchio + coal.

The reference geometry is Pinocchio's own ``buildGeomFromUrdf`` of the same URDF
(the same meshes, read by coal's assimp loader), with the scene's shapes added.
"""

from __future__ import annotations

import itertools
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from cukekin.collision._meshes import MAX_MESH_BYTES
from tests.collision_oracle import geometry_model
from tests.robots import CUBE, PANDA_URDF, UR5_URDF, cube_stl, robot_arm, robot_file

NO_GRIPPER = ck.EndEffector(())


def _share() -> Path:
    """The folder holding ``example-robot-data/`` (what its ``package://`` names start from)."""
    path = robot_file("ur_description/urdf/ur5_robot.urdf")
    return path.parents[4]


FILES = {  # name -> (URDF, SRDF) of example-robot-data
    "ur5": (UR5_URDF, "ur_description/srdf/ur5.srdf"),
    "panda": (PANDA_URDF, "panda_description/srdf/panda.srdf"),
}


def _srdf(name: str) -> Path:
    return robot_file(FILES[name][1])


def _row() -> ck.Scene:
    scene = ck.plant_row(row_distance=0.45, plants=4, fruit_per_plant=2, seed=3).scene
    scene.add_sphere((0.3, 0.25, 0.5), 0.05, name="leaf")
    return scene


def _reference(
    checker: ck.CollisionChecker, urdf: Path, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio's minimum distance and collision flag, on buildGeomFromUrdf's geometry."""
    model = checker.arm.model
    geometry = pin.buildGeomFromUrdf(
        model, str(urdf), pin.GeometryType.COLLISION, package_dirs=[str(_share())]
    )
    assert [o.name for o in geometry.geometryObjects] == [s.name for s in checker.shapes]
    ours = geometry_model(checker)
    links = geometry.ngeoms
    for k in range(links, ours.ngeoms):  # the scene's shapes, as the checker built them
        geometry.addGeometryObject(ours.geometryObjects[k])
    for k in range(links, ours.ngeoms):
        for g in range(links):
            geometry.addCollisionPair(pin.CollisionPair(g, k))
    for a, b in checker.self_pairs:
        geometry.addCollisionPair(
            pin.CollisionPair(geometry.getGeometryId(a), geometry.getGeometryId(b))
        )
    data, gdata = model.createData(), pin.GeometryData(geometry)
    for request in gdata.distanceRequests:
        request.gjk_tolerance = checker.gjk_tolerance
    distance = np.empty(len(q))
    collides = np.empty(len(q), dtype=bool)
    for i, row in enumerate(q):
        pin.computeDistances(model, data, geometry, gdata, row)
        distance[i] = min(r.min_distance for r in gdata.distanceResults)
        collides[i] = pin.computeCollisions(model, data, geometry, gdata, row, False)
    return distance, collides


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_meshes_match_pinocchio(name: str) -> None:
    arm = robot_arm(name)
    urdf = robot_file(FILES[name][0])
    checker = ck.CollisionChecker(
        arm, _row(), end_effector=NO_GRIPPER, package_dirs=[_share()], srdf=_srdf(name)
    )
    assert sum(s.kind == "mesh" for s in checker.shapes) >= 7
    q = np.random.default_rng(4).uniform(arm.lower, arm.upper, (120, arm.n))
    ours, free = checker.clearance(q), checker.free(q)
    reference, collides = _reference(checker, urdf, q)
    positive = reference > 0.0
    assert positive.sum() > 15 and (~free).sum() > 15  # both cases exercised
    np.testing.assert_allclose(ours[positive], reference[positive], rtol=0.0, atol=1e-6)
    np.testing.assert_array_equal(free, ~collides)
    assert (ours[~positive] <= 1e-6).all()


def test_the_srdf_disables_its_pairs_and_adjacency_stays() -> None:
    arm = robot_arm("ur5")
    plain = ck.CollisionChecker(arm, ck.Scene(), end_effector=NO_GRIPPER, package_dirs=[_share()])
    pruned = ck.CollisionChecker(
        arm, ck.Scene(), end_effector=NO_GRIPPER, package_dirs=[_share()], srdf=_srdf("ur5")
    )
    assert ("base_link_0", "upper_arm_link_0") in plain.self_pairs  # two joints apart
    assert ("base_link_0", "upper_arm_link_0") not in pruned.self_pairs  # the SRDF: never
    assert ("shoulder_link_0", "upper_arm_link_0") not in plain.self_pairs  # adjacent
    assert set(pruned.self_pairs) < set(plain.self_pairs)
    assert ("base_link_0", "wrist_1_link_0") in pruned.self_pairs
    # The arm folded onto its base: the wrist meets the base (and Pinocchio agrees).
    folded = np.array([0.0, -1.57, 2.9, 0.0, 0.0, 0.0])
    assert bool(pruned.free(np.zeros(6)))
    distance, _ = pruned.nearest(folded)
    assert pruned.free(folded) == (distance > 0.0)


def test_srdf_errors_name_the_argument(tmp_path: Path) -> None:
    arm = robot_arm("ur5")
    bad = tmp_path / "bad.srdf"
    bad.write_text("<robot><disable_collisions link1='a'/></robot>")
    for srdf in (tmp_path / "none.srdf", 3, "<robot", bad):
        with pytest.raises(ck.InvalidArgumentError) as info:
            ck.CollisionChecker(arm, ck.Scene(), package_dirs=[_share()], srdf=srdf)  # type: ignore[arg-type]
        assert info.value.argument == "srdf"
    for dirs in (3, [tmp_path / "missing"], [4]):
        with pytest.raises(ck.InvalidArgumentError) as info:
            ck.CollisionChecker(arm, ck.Scene(), package_dirs=dirs)  # type: ignore[arg-type]
        assert info.value.argument == "package_dirs"


def _urdf(filename: str, scale: str = "1 1 1") -> str:
    """A one-joint arm whose link carries the mesh 0.5 m up its z axis."""
    return textwrap.dedent(
        f"""\
        <robot name="cube_arm">
          <link name="base"/>
          <link name="arm">
            <visual><geometry><mesh filename="package://nowhere/visual.dae"/></geometry></visual>
            <collision>
              <origin xyz="0 0 0.5"/>
              <geometry><mesh filename="{filename}" scale="{scale}"/></geometry>
            </collision>
          </link>
          <link name="tool"/>
          <joint name="turn" type="revolute">
            <parent link="base"/><child link="arm"/><axis xyz="1 0 0"/>
            <limit lower="-1" upper="1" effort="1" velocity="1"/>
          </joint>
          <joint name="tip" type="fixed"><parent link="arm"/><child link="tool"/>
            <origin xyz="0 0 0.6"/></joint>
        </robot>
        """
    )


@pytest.mark.parametrize("filename", ["package://cubes/cube.stl", "meshes/cube.stl"])
def test_package_and_relative_names_and_the_scale(tmp_path: Path, filename: str) -> None:
    (tmp_path / "cubes").mkdir()
    (tmp_path / "meshes").mkdir()
    cube_stl(tmp_path / "cubes" / "cube.stl")
    cube_stl(tmp_path / "meshes" / "cube.stl")
    scene = ck.Scene()
    scene.add_sphere((0.0, 0.0, 0.5 + 0.2), 0.05)  # above the mesh's centre
    for scale in (1.0, 2.0):
        arm = ck.Arm.from_urdf(_urdf(filename, f"{scale} {scale} {scale}"), "tool")
        checker = ck.CollisionChecker(arm, scene, end_effector=NO_GRIPPER, package_dirs=[tmp_path])
        (shape,) = checker.shapes
        assert shape.kind == "mesh" and shape.link == "arm"
        assert shape.vertices is not None and shape.triangles is not None
        np.testing.assert_allclose(np.abs(shape.vertices).max(axis=0), scale * CUBE / 2)
        assert shape.triangles.shape == (12, 3)
        assert shape.bounding_radius == pytest.approx(scale * CUBE / 2 * np.sqrt(3))
        # The top face at 0.5 + scale * 0.05; the sphere's surface at 0.65.
        assert float(checker.clearance([0.0])) == pytest.approx(0.15 - scale * CUBE / 2, abs=1e-6)


def _run(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=120
    )


_BAD_MESH = """
    import sys
    import cukekin as ck
    urdf = {urdf!r}
    arm = ck.Arm.from_urdf(urdf, "tool")
    try:
        ck.CollisionChecker(arm, ck.Scene(), package_dirs=[{folder!r}])
    except ck.CukekinError as exc:
        print(type(exc).__name__, exc)
        sys.exit(3)
    print("loaded")
"""


def _garbage(path: Path) -> None:
    path.write_bytes(np.random.default_rng(0).integers(0, 256, 5000, dtype=np.uint8).tobytes())


def _huge(path: Path) -> None:
    with path.open("wb") as file:  # a sparse file: nothing written
        file.truncate(MAX_MESH_BYTES + 1)


_BAD: list[tuple[str, Any, str]] = [
    ("missing.stl", None, "not found"),
    ("empty.stl", lambda p: p.write_bytes(b""), "empty file"),
    ("garbage.stl", _garbage, "could not be read"),
    ("garbage.dae", _garbage, "could not be read"),
    ("no_facets.stl", lambda p: p.write_text("solid x\nendsolid x\n"), "garbage"),
    ("huge.stl", _huge, "bytes, more than"),
]


@pytest.mark.parametrize(("name", "make", "message"), _BAD)
def test_bad_mesh_files_give_a_clear_error(
    tmp_path: Path, name: str, make: Any, message: str
) -> None:
    if make is not None:
        make(tmp_path / name)
    code = _BAD_MESH.format(urdf=_urdf(name), folder=str(tmp_path))
    result = _run(code)
    assert result.returncode == 3, result.stdout + result.stderr
    assert result.stdout.startswith("CukekinError"), result.stdout
    if message != "garbage":
        assert message in result.stdout.lower(), result.stdout
    assert name in result.stdout


def _dense(path: np.ndarray, step: float = 0.002) -> np.ndarray:
    """The polyline through the rows of ``path``, sampled every ``step`` rad (max norm)."""
    rows = [path[:1]]
    for a, b in itertools.pairwise(path):
        count = max(1, int(np.ceil(np.abs(b - a).max() / step)))
        rows.append(a + np.linspace(0.0, 1.0, count + 1)[1:, None] * (b - a))
    return np.concatenate(rows)


def test_ur5_path_checks_among_a_plant_row() -> None:
    arm = robot_arm("ur5")
    checker = ck.CollisionChecker(arm, _row(), package_dirs=[_share()], srdf=_srdf("ur5"))
    rng = np.random.default_rng(8)
    lower, upper = np.maximum(arm.lower, -np.pi), np.minimum(arm.upper, np.pi)
    q = rng.uniform(lower, upper, (100, arm.n))
    free = q[checker.free(q)]
    start = free[0]
    # A short step stays free; the straight line to a far configuration collides.
    near = start + 0.02 * (free[1] - start)
    assert checker.check_segment(start, near).ok
    assert checker.free(_dense(np.stack([start, near]))).all()
    far = next(b for b in free[1:] if not checker.free(_dense(np.stack([start, b]))).all())
    report = checker.check_segment(start, far)
    assert not report.ok
    assert report.pair is not None and all(report.pair)  # the first collision, named


def test_mimic_fingers_follow_their_primary() -> None:
    # The Checker takes the arm's q (the Panda's second finger mimics the first and takes no
    # entry) and places the follower's shapes by the <mimic> rule in C++: its clearance is
    # that of a Pinocchio GeometryModel on the same mimic model.
    arm = robot_arm("panda")
    assert any("Mimic" in j.shortname() for j in arm.model.joints)
    checker = ck.CollisionChecker(
        arm, _row(), end_effector=NO_GRIPPER, package_dirs=[_share()], srdf=_srdf("panda")
    )
    reads = arm.core.joint_reads()
    finger = arm.model.getJointId("panda_finger_joint1")
    follower = arm.model.getJointId("panda_finger_joint2")
    # It reads the primary's entry and moves as a prismatic joint (Pinocchio holds the joint a
    # mimic copies in its unaligned form).
    assert reads[follower][:3] == ("JointModelPrismaticUnaligned", reads[finger][1], 1)
    assert reads[follower][3:] == (1.0, 0.0)  # multiplier 1, offset 0
    q = np.random.default_rng(5).uniform(arm.lower, arm.upper, (40, arm.n))
    # Pinocchio's own distances and collisions on the same mimic model (a Python loop).
    geometry = geometry_model(checker)
    data, gdata = arm.model.createData(), pin.GeometryData(geometry)
    for request in gdata.distanceRequests:
        request.gjk_tolerance = checker.gjk_tolerance
    reference, collides = np.empty(len(q)), np.empty(len(q), dtype=bool)
    for i, row in enumerate(q):
        pin.computeDistances(arm.model, data, geometry, gdata, row)
        reference[i] = min(r.min_distance for r in gdata.distanceResults)
        collides[i] = pin.computeCollisions(arm.model, data, geometry, gdata, row, False)
    positive = reference > 0.0
    assert positive.sum() > 5 and collides.sum() > 5  # both cases are exercised
    np.testing.assert_allclose(checker.clearance(q)[positive], reference[positive], atol=1e-6)
    np.testing.assert_array_equal(checker.free(q), ~collides)


@pytest.fixture(scope="module")
def panda() -> ck.CollisionChecker:
    """The stock example-robot-data Panda (its second finger a mimic) before a plant row."""
    return ck.CollisionChecker(
        robot_arm("panda"), _row(), package_dirs=[_share()], srdf=_srdf("panda")
    )


def test_a_mimic_arm_checks_paths(panda: ck.CollisionChecker) -> None:
    # check_segment, check_path, check and plan_path raised "expected revolute or
    # prismatic joints ... JointModelMimic" on the Panda (free and clearance worked).
    arm = panda.arm
    rng = np.random.default_rng(6)
    q = rng.uniform(arm.lower, arm.upper, (200, arm.n))
    free = q[panda.free(q)]
    start = free[0]
    near = start + 0.05 * (free[1] - start)
    report = panda.check_segment(start, near)
    assert report.ok == bool(panda.free(_dense(np.stack([start, near]))).all())
    far = next(b for b in free[1:] if not panda.free(_dense(np.stack([start, b]))).all())
    report = panda.check_segment(start, far)
    assert not report.ok and report.pair is not None and report.q is not None
    assert not panda.free(report.q)
    assert panda.check_path(np.stack([start, near])).ok == panda.check_segment(start, near).ok
    move = ck.sampled_cycloidal(start, near, duration=0.5)
    assert panda.check(move).ok == bool(panda.free(_dense(move.q)).all())


def test_a_mimic_arm_plans_free_paths(panda: ck.CollisionChecker) -> None:
    arm = panda.arm
    rng = np.random.default_rng(11)
    q = rng.uniform(arm.lower, arm.upper, (400, arm.n))
    free = q[panda.free(q)]
    start = free[0]
    goal = next(b for b in free[1:] if not panda.free(_dense(np.stack([start, b]))).all())
    # 551 iterations, 8 s on a quiet machine; the seed fixes the path whatever the load, so
    # the timeout only has to outlast a loaded machine (20 s did not, at load 8).
    path = ck.plan_path(panda, start, goal, timeout=90.0, seed=0)
    np.testing.assert_array_equal(path[[0, -1]], np.stack([start, goal]))
    assert panda.free(_dense(path)).all()  # dense checks of the planned path
    finger = arm.model.getJointId("panda_finger_joint1")
    assert arm.model.joints[finger].idx_q < arm.n  # the fingers move with the path


def test_the_mimic_finger_sweeps_with_its_primary(panda: ck.CollisionChecker) -> None:
    # The follower finger's shapes move when the primary finger's coordinate moves.
    arm = panda.arm
    weights = panda.motion_weights()
    column = int(arm.model.joints[arm.model.getJointId("panda_finger_joint1")].idx_q)
    followers = [k for k, s in enumerate(panda.shapes) if s.link == "panda_rightfinger"]
    leaders = [k for k, s in enumerate(panda.shapes) if s.link == "panda_leftfinger"]
    assert followers and leaders
    assert (weights[followers, column] >= 1.0).all() and (weights[leaders, column] >= 1.0).all()


def test_an_arm_other_than_the_cucumber_arm_gets_no_gripper_unasked() -> None:
    # A CollisionChecker on the UR5 attached the cucumber arm's gripper to tool0 silently.
    ur5 = robot_arm("ur5")
    plain = ck.CollisionChecker(ur5, ck.Scene(), package_dirs=[_share()])
    assert plain.end_effector.shapes == ()
    assert not any(s.name.startswith("end_effector/") for s in plain.shapes)
    asked = ck.CollisionChecker(
        ur5, ck.Scene(), package_dirs=[_share()], end_effector=ck.default_end_effector(ur5)
    )
    assert len(asked.shapes) == len(plain.shapes) + 4
    cucumber = ck.CollisionChecker(ck.CucumberArm(), ck.Scene())
    assert [s.name for s in cucumber.end_effector.shapes] == [
        "palm",
        "finger_left",
        "finger_right",
        "cutter",
    ]
    assert (
        len(ck.CollisionChecker(ck.Arm(ck.CucumberArm().dh), ck.Scene()).end_effector.shapes) == 0
    )


def _mimic_urdf(mimic: bool) -> str:
    """Two revolute joints and a third that mimics the first (multiplier -2, offset 0.1) or not."""
    rule = '<mimic joint="j0" multiplier="-2" offset="0.1"/>' if mimic else ""

    def link(name: str) -> str:
        return (
            f'<link name="{name}"><collision><origin xyz="0.15 0 0"/><geometry>'
            '<box size="0.3 0.05 0.05"/></geometry></collision></link>'
        )

    def joint(name: str, parent: str, child: str, extra: str = "") -> str:
        return (
            f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            '<origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>'
            f'<limit lower="-1" upper="1" velocity="1" effort="1"/>{extra}</joint>'
        )

    return (
        '<robot name="m"><link name="base"/>'
        + link("a")
        + link("b")
        + link("c")
        + '<joint name="j0" type="revolute"><parent link="base"/><child link="a"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>'
        + joint("j1", "a", "b")
        + joint("j2", "b", "c", rule)
        + "</robot>"
    )


def test_a_mimic_rule_with_multiplier_and_offset_matches_the_expanded_free_arm() -> None:
    # The oracle is the arm without mimic at q expanded by the URDF's rule in numpy (what
    # collision/_mimic.py did on every batch before the Checker took the arm's q itself).
    mimic, free = ck.Arm.from_urdf(_mimic_urdf(True)), ck.Arm.from_urdf(_mimic_urdf(False))
    assert (mimic.n, free.n) == (2, 3)
    scene = ck.Scene()
    rng = np.random.default_rng(3)
    scene.add_points(rng.uniform((-0.2, -0.9, -0.1), (0.9, 0.9, 0.1), (60, 3)), 0.02, name="cloud")
    options: dict[str, Any] = {"end_effector": NO_GRIPPER, "self_collision": False}
    ours = ck.CollisionChecker(mimic, scene, **options)
    oracle = ck.CollisionChecker(free, scene, **options)
    q = rng.uniform(mimic.lower, mimic.upper, (300, 2))
    expanded = np.column_stack([q, -2.0 * q[:, 0] + 0.1])
    np.testing.assert_allclose(ours.clearance(q), oracle.clearance(expanded), atol=1e-9)
    np.testing.assert_array_equal(ours.free(q), oracle.free(expanded))
    assert 0 < ours.free(q).sum() < len(q)  # both answers occur
    # The follower's sweep goes to its primary's column, times |multiplier|.
    weights = ours.motion_weights()
    assert weights.shape == (len(ours.shapes), 2)
    np.testing.assert_allclose(
        weights[:, 0], oracle.motion_weights()[:, 0] + 2.0 * oracle.motion_weights()[:, 2]
    )
