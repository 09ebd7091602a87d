"""The arm's collision geometry, built once per arm and kept by its C++ Robot.

``collision._geometry.link_geometry`` builds the links' shapes on an arm's first
checker and hands them to ``Robot.keep_geometry``; every later checker of the arm
(with the same mesh folders) takes them from the Robot in C++, the end-effector's
shapes staying the checker's own argument.
"""

from __future__ import annotations

import os
import textwrap
import threading
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import cukekin as ck
from cukekin._core.col import Checker as CoreChecker
from cukekin.collision import _geometry
from cukekin.collision._core import SceneArrays, core_checker
from cukekin.collision._meshes import package_directories
from tests.robots import CUBE, cube_stl

NO_GRIPPER = ck.EndEffector()


_MESH_ARM = textwrap.dedent(
    """\
    <robot name="cube_arm">
      <link name="base">
        <collision><geometry><box size="0.2 0.2 0.05"/></geometry></collision>
      </link>
      <link name="arm">
        <collision><origin xyz="0 0 0.5"/>
          <geometry><mesh filename="package://cubes/cube.stl"/></geometry></collision>
        <collision><origin xyz="0 0 0.2"/><geometry><sphere radius="0.03"/></geometry></collision>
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


@pytest.fixture
def mesh_arm(tmp_path: Path) -> tuple[ck.Arm, Path]:
    (tmp_path / "cubes").mkdir()
    cube_stl(tmp_path / "cubes" / "cube.stl")
    return ck.Arm.from_urdf(_MESH_ARM, "tool"), tmp_path


def _count_builds(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """A list that grows by one each time the links' shapes are built from the URDF."""
    builds: list[int] = []
    build = _geometry._urdf_shapes

    def counted(arm: Any, folders: list[Path]) -> list[_geometry.ArmShape]:
        builds.append(1)
        return build(arm, folders)

    monkeypatch.setattr(_geometry, "_urdf_shapes", counted)
    return builds


def test_the_links_are_built_once_per_arm_and_shared(monkeypatch: pytest.MonkeyPatch) -> None:
    builds = _count_builds(monkeypatch)
    arm = ck.CucumberArm()
    row = ck.plant_row()
    first = ck.CollisionChecker(arm, row.scene)
    second = ck.CollisionChecker(arm, ck.Scene(), margin=0.01)
    third = first.without(*(o.name for o in row.scene.obstacles[:1]))
    assert len(builds) == 1
    assert [s.name for s in first.shapes] == [s.name for s in second.shapes]
    # Each checker still has its own end-effector: the paper's gripper, or none asked.
    bare = ck.CollisionChecker(arm, row.scene, end_effector=NO_GRIPPER)
    assert len(builds) == 1
    links = [s for s in first.shapes if not s.name.startswith("end_effector/")]
    assert [s.name for s in bare.shapes] == [s.name for s in links]
    q = np.random.default_rng(0).uniform(arm.lower, arm.upper, (64, 4))
    assert third.free(q).tolist() == ck.CollisionChecker(arm, third.scene).free(q).tolist()
    # Another arm of the same table builds its own (once per arm, not per process).
    ck.CollisionChecker(ck.CucumberArm(), row.scene)
    assert len(builds) == 2


def test_the_kept_shapes_are_the_built_ones(mesh_arm: tuple[ck.Arm, Path]) -> None:
    arm, folder = mesh_arm
    folders = package_directories([folder])
    built = _geometry._urdf_shapes(arm, folders)
    kept = _geometry.link_shapes(_geometry.link_geometry(arm, folders))
    assert [s.kind for s in kept] == ["box", "mesh", "sphere"]
    for a, b in zip(built, kept, strict=True):
        assert (a.name, a.kind, a.params, a.joint, a.link) == (
            b.name,
            b.kind,
            b.params,
            b.joint,
            b.link,
        )
        np.testing.assert_array_equal(a.transform_shape_to_joint, b.transform_shape_to_joint)
        if a.vertices is None:
            assert b.vertices is None and b.triangles is None
        else:
            assert b.vertices is not None and b.triangles is not None
            np.testing.assert_array_equal(a.vertices, b.vertices)
            np.testing.assert_array_equal(a.triangles, b.triangles)
            assert not b.vertices.flags.writeable and not b.triangles.flags.writeable
            with pytest.raises(ValueError):
                b.vertices.flags.writeable = True


def test_a_checker_of_kept_shapes_gives_the_answers_of_one_of_fresh_shapes(
    mesh_arm: tuple[ck.Arm, Path],
) -> None:
    arm, folder = mesh_arm
    scene = ck.Scene()
    scene.add_sphere((0.0, 0.0, 0.5 + 0.2), 0.05)
    scene.add_box((0.0, 0.3, 0.4), (0.1, 0.1, 0.1))
    first = ck.CollisionChecker(arm, scene, end_effector=NO_GRIPPER, package_dirs=[folder])
    second = ck.CollisionChecker(arm, scene, end_effector=NO_GRIPPER, package_dirs=[folder])
    q = np.linspace(-1.0, 1.0, 41)[:, None]
    np.testing.assert_array_equal(first.clearance(q), second.clearance(q))
    assert float(first.clearance([0.0])) == pytest.approx(0.15 - CUBE / 2, abs=1e-6)


def _bigger_cube_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A new package folder whose cubes/cube.stl is a cube twice as big as ``cube_stl``'s."""
    other = tmp_path_factory.mktemp("other")
    (other / "cubes").mkdir()
    cube_stl(other / "cubes" / "cube.stl")
    text = (other / "cubes" / "cube.stl").read_text()
    (other / "cubes" / "cube.stl").write_text(text.replace("0.05", "0.1"))
    return other


def test_other_mesh_folders_build_their_own(
    mesh_arm: tuple[ck.Arm, Path], tmp_path_factory: pytest.TempPathFactory
) -> None:
    arm, folder = mesh_arm
    other = _bigger_cube_folder(tmp_path_factory)
    small = ck.CollisionChecker(arm, ck.Scene(), end_effector=NO_GRIPPER, package_dirs=[folder])
    big = ck.CollisionChecker(arm, ck.Scene(), end_effector=NO_GRIPPER, package_dirs=[other])
    assert small.shapes[1].bounding_radius == pytest.approx(CUBE / 2 * np.sqrt(3))
    assert big.shapes[1].bounding_radius == pytest.approx(CUBE * np.sqrt(3))


def test_checkers_built_at_once_on_threads_share_one_geometry(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    arm = ck.CucumberArm()
    results: list[Any] = []
    start = threading.Barrier(8)

    def build() -> None:
        start.wait()
        results.append(_geometry.link_geometry(arm, []))

    threads = [threading.Thread(target=build) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    kept = arm.core.geometry(_geometry._geometry_key([]))
    assert kept is not None and len(results) == 8
    # Every thread got the shapes kept (the first one in): the same names and values.
    for geometry in results:
        assert geometry.names == kept.names
        np.testing.assert_array_equal(geometry.placements, kept.placements)


def _geometry_args(count: int = 1) -> dict[str, Any]:
    return {
        "names": [f"s{k}" for k in range(count)],
        "links": [""] * count,
        "kinds": np.zeros(count, np.int32),
        "params": np.full((count, 3), 0.1),
        "placements": np.tile(np.array([1.0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]), (count, 1)),
        "joints": np.ones(count, np.int32),
        "vertices": np.zeros((0, 3)),
        "triangles": np.zeros((0, 3), np.int32),
    }


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"names": ["a", "b"]}, "names, links"),
        ({"params": np.zeros((1, 2))}, "names, links"),
        ({"joints": np.array([99], np.int32)}, "joint index out of range"),
        ({"joints": np.array([-1], np.int32)}, "joint index out of range"),
        ({"vertices": np.zeros((3, 3))}, "vertex and triangle counts"),
        (
            {"kinds": np.array([4], np.int32), "params": np.array([[3.5, 1.0, 0.0]])},
            "vertex and triangle counts",
        ),
        (
            {"kinds": np.array([4], np.int32), "params": np.array([[np.nan, 1.0, 0.0]])},
            "vertex and triangle counts",
        ),
        (
            {"kinds": np.array([4], np.int32), "params": np.array([[4.0, 1.0, 0.0]])},
            "vertex and triangle counts",
        ),
    ],
)
def test_keep_geometry_refuses_arrays_that_do_not_fit(change: dict[str, Any], message: str) -> None:
    robot = ck.CucumberArm().core
    with pytest.raises(ValueError, match=message):
        robot.keep_geometry("bad", **{**_geometry_args(), **change})
    assert robot.geometry("bad") is None


def test_the_first_kept_wins_and_the_store_is_bounded() -> None:
    robot = ck.CucumberArm().core
    first = robot.keep_geometry("k", **_geometry_args(1))
    again = robot.keep_geometry("k", **_geometry_args(2))
    assert first.count == again.count == 1
    for k in range(40):  # hostile: a new folder list per checker never grows the store past 16
        made = robot.keep_geometry(f"key {k}", **_geometry_args(2))
        assert made.count == 2
    kept = [k for k in range(40) if robot.geometry(f"key {k}") is not None]
    assert len(kept) == 15  # "k" took one of the 16


def test_a_checker_refuses_the_geometry_of_another_robot() -> None:
    arm, other = ck.CucumberArm(), ck.CucumberArm()
    links = _geometry.link_geometry(other, [])
    with pytest.raises(ValueError, match="another robot"):
        core_checker(arm.core, links, [], SceneArrays(()), [])
    assert isinstance(core_checker(other.core, links, [], SceneArrays(()), []), CoreChecker)


def test_a_tool_mesh_without_its_vertices_is_refused() -> None:
    arm = ck.CucumberArm()
    links = _geometry.link_geometry(arm, [])
    mesh = _geometry.ArmShape("m", "mesh", (3.0, 1.0, 0.0), 1, np.eye(4))
    with pytest.raises(ValueError, match="tool"):
        core_checker(arm.core, links, [mesh], SceneArrays(()), [])


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork")
def test_a_forked_child_takes_the_kept_geometry(monkeypatch: pytest.MonkeyPatch) -> None:
    arm = ck.CucumberArm()
    ck.CollisionChecker(arm, ck.Scene())  # kept in the parent
    builds = _count_builds(monkeypatch)
    pid = os.fork()
    if pid == 0:  # the child: no lock to inherit, the parent's shapes kept
        code = 1
        try:
            checker = ck.CollisionChecker(arm, ck.Scene())
            code = 0 if not builds and bool(checker.free(np.zeros(4))) else 2
        finally:
            os._exit(code)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0


def test_a_relative_mesh_folder_is_keyed_by_where_it_points(
    mesh_arm: tuple[ck.Arm, Path],
    tmp_path_factory: pytest.TempPathFactory,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The same relative name from two working folders names two folders: the second
    # checker reads its own cube, not the first's kept one.
    arm, folder = mesh_arm
    other = _bigger_cube_folder(tmp_path_factory)
    scene = ck.Scene()
    scene.add_sphere((0.2, 0.0, 0.5), 0.05, name="ball")  # 0.1 m from the cube, 0.05 from the big
    monkeypatch.chdir(folder)
    small = ck.CollisionChecker(arm, scene, end_effector=NO_GRIPPER, package_dirs=["."])
    monkeypatch.chdir(other)
    big = ck.CollisionChecker(arm, scene, end_effector=NO_GRIPPER, package_dirs=["."])
    assert small.shapes[1].bounding_radius == pytest.approx(CUBE / 2 * np.sqrt(3))
    assert big.shapes[1].bounding_radius == pytest.approx(CUBE * np.sqrt(3))
    assert float(small.clearance([0.0])) == pytest.approx(0.1, abs=1e-6)
    assert float(big.clearance([0.0])) == pytest.approx(0.05, abs=1e-6)
    # Back in the first folder the first geometry is kept, not built again.
    monkeypatch.chdir(folder)
    again = ck.CollisionChecker(arm, scene, end_effector=NO_GRIPPER, package_dirs=["."])
    assert again.shapes[1].bounding_radius == small.shapes[1].bounding_radius
    # A checker keeps where its folders pointed: without() from elsewhere reads the same cube.
    monkeypatch.chdir(other)
    assert small.without().shapes[1].bounding_radius == small.shapes[1].bounding_radius


def test_the_links_inner_balls_are_computed_once_and_reused(
    mesh_arm: tuple[ck.Arm, Path],
) -> None:
    arm, folder = mesh_arm
    geometry = _geometry.link_geometry(arm, package_directories([folder]))
    assert geometry.inner_balls is None  # no checker yet: nothing searched
    first = ck.CollisionChecker(arm, ck.Scene(), end_effector=NO_GRIPPER, package_dirs=[folder])
    kept = geometry.inner_balls
    assert kept is not None and len(kept) == geometry.count
    assert len(kept[1]) > 0 and len(kept[1]) % 4 == 0  # the closed cube mesh has some
    second = ck.CollisionChecker(arm, ck.Scene(), end_effector=NO_GRIPPER, package_dirs=[folder])
    assert geometry.inner_balls == kept  # kept once: the second checker did not replace it
    for checker in (first, second):
        for g in range(geometry.count):
            got = np.asarray(checker._core.inner_balls(g), dtype=np.float64)
            np.testing.assert_array_equal(got, np.asarray(kept[g], dtype=np.float64))


@pytest.mark.parametrize("index", [3, -1, 2**31 - 1])
def test_a_kept_mesh_with_a_triangle_out_of_range_is_refused_by_the_checker(index: int) -> None:
    # keep_geometry checks sizes, not values: the checker must refuse the mesh before its
    # inner balls are searched (which read the vertices the triangles name).
    arm = ck.CucumberArm()
    triangles = np.array([[0, 1, 2], [0, 2, index]], np.int32)
    links = arm.core.keep_geometry(
        "hostile",
        **{
            **_geometry_args(),
            "kinds": np.array([4], np.int32),
            "params": np.array([[3.0, 2.0, 0.0]]),
            "vertices": np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]),
            "triangles": triangles,
        },
    )
    for _ in range(2):  # the first checker, and one after it
        with pytest.raises(ValueError, match="triangle index out of range"):
            core_checker(arm.core, links, [], SceneArrays(()), [])
    assert links.inner_balls is None


def test_a_kept_empty_mesh_is_refused_by_the_checker() -> None:
    arm = ck.CucumberArm()
    links = arm.core.keep_geometry(
        "empty",
        **{**_geometry_args(), "kinds": np.array([4], np.int32), "params": np.zeros((1, 3))},
    )
    with pytest.raises(ValueError, match="3 vertices and 1 triangle"):
        core_checker(arm.core, links, [], SceneArrays(()), [])
    assert links.inner_balls is None
