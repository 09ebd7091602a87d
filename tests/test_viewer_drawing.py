"""What the viewer draws and writes (issue 34 item 13, issue 35 items 2 and 10, issue 33
items 4 and 5): the checker's end-effector (none on a UR5 unless given), the Panda's mimic
finger, a warning for missing meshes, colours by kind with a legend, the
time with its unit, an atomic export that refuses FIFOs and symbolic links, IPv6 URLs."""

from __future__ import annotations

import os
import subprocess
import sys
import types
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from cukekin.collision._geometry import checked_geometry
from cukekin.collision._meshes import package_directories
from cukekin.view._arm_geometry import END_EFFECTOR_COLOR, ArmGeometry
from cukekin.view._nodes import FRUIT_COLOR, OBSTACLE_COLOR, STEM_COLOR, shape_color
from cukekin.view._shapes import read_shape
from cukekin.view._viewer import _end_effector

from .robots import ROBOTS, robot_file

pytest.importorskip("viser")


def test_the_checkers_end_effector_is_drawn_where_it_checks_it() -> None:
    arm = ck.CucumberArm()
    checker = ck.CollisionChecker(arm, ck.Scene())
    tool_shapes = checker.end_effector.shapes
    assert tool_shapes  # the paper's gripper and cutter
    geometry = ArmGeometry(arm, (), checker.end_effector)
    drawn = [p for p in geometry.parts if p.name.startswith("end_effector_")]
    assert [p.name for p in drawn] == [f"end_effector_{s.name}" for s in tool_shapes]
    assert all(p.color == END_EFFECTOR_COLOR for p in drawn)
    q = np.array([0.2, 0.7, -0.9, 0.2])
    poses = geometry.poses(q)[-len(tool_shapes) :]
    for pose, shape in zip(poses, tool_shapes, strict=True):
        expected = arm.fk(q) @ shape.transform_shape_to_tool
        np.testing.assert_allclose(pose, expected, atol=1e-12)


def test_a_viewer_with_a_checker_draws_its_end_effector_and_scene() -> None:
    arm = ck.CucumberArm()
    row = ck.plant_row()
    checker = ck.CollisionChecker(arm, row.scene)
    with ck.Viewer(arm, checker=checker, port=0) as viewer:
        names = [p.name for p in viewer._geometry.parts]
        assert sum(n.startswith("end_effector_") for n in names) == len(checker.end_effector.shapes)
        assert "fruit (obstacle)" in viewer._legend and "stems" in viewer._legend
    with pytest.raises(ck.InvalidArgumentError, match=r"^checker"):
        ck.Viewer(ck.CucumberArm(), checker=checker, port=0)  # another arm's


def test_a_urdf_whose_meshes_are_missing_warns() -> None:
    arm = ck.Arm.from_urdf(robot_file(ROBOTS["panda"][0]), "panda_hand")
    with pytest.warns(UserWarning, match="mesh_dirs"):
        geometry = ArmGeometry(arm)
    assert geometry.parts[0].name.startswith("link_")


def test_fruit_stems_and_leaves_have_their_own_colours() -> None:
    def colour(name: str) -> tuple[int, int, int]:
        return shape_color(read_shape({"center": [0, 0, 0], "radius": 0.1, "name": name}))

    assert colour("fruit0_1") == FRUIT_COLOR
    assert colour("stem3") == STEM_COLOR
    assert colour("leaf2") == OBSTACLE_COLOR
    assert len({colour("fruit0_1"), colour("stem3"), colour("leaf2")}) == 3


def test_the_panel_shows_the_time_with_its_unit() -> None:
    arm = ck.CucumberArm()
    move = ck.sampled_cycloidal(np.zeros(4), np.array([0.3, 0.5, -0.4, -0.1]), duration=3.0)
    with ck.Viewer(arm, port=0) as viewer:
        viewer.play(move)
        assert viewer._clock.content.endswith("of 3.00 s")
        assert viewer._slider.label == "time [s]"


@pytest.fixture
def viewer() -> Iterator[ck.Viewer]:
    opened = ck.Viewer(ck.CucumberArm(), port=0)
    yield opened
    opened.close()


def test_save_html_replaces_the_file_whole(viewer: ck.Viewer, tmp_path: Path) -> None:
    target = tmp_path / "page.html"
    target.write_text("old")
    os.chmod(target, 0o640)
    viewer.save_html(target)
    assert target.read_text().startswith("<!")
    assert (target.stat().st_mode & 0o777) == 0o640
    assert [p.name for p in tmp_path.iterdir()] == ["page.html"]  # no temporary left


def test_save_html_refuses_a_symbolic_link_and_keeps_its_target(
    viewer: ck.Viewer, tmp_path: Path
) -> None:
    precious = tmp_path / "precious.txt"
    precious.write_text("keep me")
    link = tmp_path / "page.html"
    link.symlink_to(precious)
    with pytest.raises(ck.InvalidArgumentError, match=r"^path.*symbolic link"):
        viewer.save_html(link)
    assert precious.read_text() == "keep me"
    assert link.is_symlink()


def test_save_html_onto_a_fifo_is_refused_at_once(tmp_path: Path) -> None:
    fifo = tmp_path / "page.html"
    os.mkfifo(fifo)
    code = (
        "import cukekin as ck\n"
        "with ck.Viewer(ck.CucumberArm(), port=0) as v:\n"
        "    try:\n"
        f"        v.save_html({str(fifo)!r})\n"
        "    except ck.InvalidArgumentError as e:\n"
        "        print('refused:', e)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert "refused: path" in done.stdout, done.stdout + done.stderr


def test_the_cli_export_refuses_a_fifo(tmp_path: Path) -> None:
    fifo = tmp_path / "page.html"
    os.mkfifo(fifo)
    done = subprocess.run(
        [sys.executable, "-m", "cukekin", "view", "--html", str(fifo)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 2 and "--html" in done.stderr, done.stderr


def test_an_interrupted_export_leaves_the_old_page(viewer: ck.Viewer, tmp_path: Path) -> None:
    target = tmp_path / "page.html"
    target.write_text("old")
    viewer._server.get_scene_serializer = None
    with pytest.raises(TypeError):
        viewer.save_html(target)
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["page.html"]


def test_an_ipv6_url_has_brackets() -> None:
    try:
        opened = ck.Viewer(ck.CucumberArm(), port=0, host="::1")
    except ck.InvalidArgumentError:
        pytest.skip("no IPv6 loopback on this machine")
    with opened as viewer:
        assert viewer.url == f"http://[::1]:{viewer.port}"


def _packages() -> Path:
    return robot_file("ur_description/urdf/ur5_robot.urdf").parents[4]


def test_the_pandas_mimic_finger_follows_the_first() -> None:
    # example-robot-data's Panda: panda_finger_joint2 mimics panda_finger_joint1 (issue 33)
    arm = ck.Arm.from_urdf(robot_file(ROBOTS["panda"][0]), "panda_hand")
    geometry = ArmGeometry(arm, [_packages()])
    names = [p.name for p in geometry.parts]
    # the reference: the URDF without mimic, the second finger given the first's value
    free = pin.buildModelFromXML(arm.urdf)
    visual, _ = checked_geometry(
        types.SimpleNamespace(urdf=arm.urdf, model=free),  # type: ignore[arg-type]
        True,
        package_directories([_packages()]),
    )
    data, visual_data = free.createData(), pin.GeometryData(visual)
    right = names.index("panda_rightfinger_0")
    moved = []
    for finger in (0.0, 0.02, 0.04):
        q = np.array([0.1, -0.3, 0.2, -1.5, 0.3, 1.2, 0.4, finger])
        poses = geometry.poses(q)
        pin.framesForwardKinematics(free, data, np.append(q, finger))
        pin.updateGeometryPlacements(free, data, visual, visual_data)
        for k, obj in enumerate(visual.geometryObjects):
            np.testing.assert_allclose(
                poses[names.index(obj.name)], visual_data.oMg[k].homogeneous, atol=1e-12
            )
        moved.append(poses[right][:3, 3])
    hand = arm.fk(np.array([0.1, -0.3, 0.2, -1.5, 0.3, 1.2, 0.4, 0.0]))
    # the right finger slides along the hand's -y by the first finger's value
    np.testing.assert_allclose(hand[:3, :3].T @ (moved[2] - moved[0]), [0, -0.04, 0], atol=1e-12)


def test_the_viewer_draws_the_checkers_rule_for_the_end_effector() -> None:
    ur5 = ck.Arm.from_urdf(robot_file(ROBOTS["ur5"][0]), "tool0")
    assert _end_effector(ur5, None, None) is None  # no cucumber gripper on a UR5
    checker = ck.CollisionChecker(ur5, ck.Scene(), package_dirs=[_packages()])
    assert _end_effector(ur5, checker, None) is checker.end_effector
    assert (
        not ArmGeometry(ur5, [_packages()], checker.end_effector)
        .parts[-1]
        .name.startswith("end_effector_")
    )
    gripper = ck.default_end_effector(ur5)
    assert _end_effector(ur5, None, gripper) is gripper
    locked = ck.CucumberArm().locked({"waist": 0.0})  # still the paper's arm: its gripper
    drawn = _end_effector(locked, None, None)
    assert drawn is not None
    assert [s.name for s in drawn.shapes] == [
        s.name for s in ck.CollisionChecker(locked, ck.Scene()).end_effector.shapes
    ]
    with ck.Viewer(ur5, port=0, mesh_dirs=[_packages()]) as viewer:
        assert not any(p.name.startswith("end_effector_") for p in viewer._geometry.parts)
