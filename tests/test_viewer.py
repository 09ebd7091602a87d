"""cukekin.Viewer without a browser: geometry, playback state, the exported page, bad input."""

from __future__ import annotations

import base64
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cukekin as ck
from cukekin.view._arm_geometry import ArmGeometry
from cukekin.view._meshes import capsule_mesh, cylinder_mesh
from cukekin.view._nodes import wxyz

from .robots import ROBOTS, robot_file, ur5_model


@pytest.fixture
def viewer(arm: ck.CucumberArm) -> Iterator[ck.Viewer]:
    box = ck.KeepOutBox((0.75, 0.2, 0.0), (0.8, 0.25, 1.2))
    with ck.Viewer(arm, [box], targets=[0.7, 0.2, 0.67], port=0) as v:
        yield v


@pytest.fixture(scope="module")
def move() -> ck.Trajectory:
    return ck.sampled_cycloidal(np.zeros(4), np.radians([30.0, 40.0, -30.0, 10.0]), 0.6)


@given(st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda v: np.linalg.norm(v) > 0.1))
def test_wxyz_is_pinocchios_quaternion(coeffs: list[float]) -> None:
    quat = pin.Quaternion(*coeffs).normalized()  # (w, x, y, z)
    rotation = quat.toRotationMatrix()
    got = wxyz(rotation)
    want = np.array([quat.w, quat.x, quat.y, quat.z])
    assert min(np.abs(got - want).max(), np.abs(got + want).max()) < 1e-12


def test_the_cucumber_arms_visuals_follow_its_joints(arm: ck.CucumberArm) -> None:
    geometry = ArmGeometry(arm)
    names = [part.name for part in geometry.parts]  # the base disc and the links' cylinders
    assert names == ["base_link_0", "link1_0", "link2_0", "link3_0", "link4_0"]
    radius = np.linalg.norm(geometry.parts[3].vertices[:, :2], axis=1).max()
    assert radius == pytest.approx(0.02)  # the URDF's cylinder
    assert np.ptp(geometry.parts[3].vertices[:, 2]) == pytest.approx(arm.lengths[2])
    q = arm.ik([0.70, 0.20, 0.67]).q
    poses = geometry.poses(q)
    data = arm.data()
    pin.framesForwardKinematics(arm.model, data, q)
    wrist = poses[-1]  # link4's cylinder: from the wrist joint to the tool, along it
    joint4 = np.array(data.oMi[arm.model.njoints - 1].translation)
    tool = arm.fk(q)[:3, 3]
    np.testing.assert_allclose(wrist[:3, 3], (joint4 + tool) / 2.0, atol=1e-12)
    axis = (tool - joint4) / np.linalg.norm(tool - joint4)
    assert abs(float(wrist[:3, 2] @ axis)) == pytest.approx(1.0)


def test_a_urdf_arms_meshes_are_drawn() -> None:
    path = robot_file(ROBOTS["panda"][0])
    arm = ck.Arm.from_urdf(path, "panda_hand")
    packages = str(path).split("/robots/")[0].rsplit("/", 1)[0]  # holds example-robot-data/
    geometry = ArmGeometry(arm, [packages])
    assert geometry.parts[1].name == "panda_link1_0"
    assert all(len(part.faces) > 100 for part in geometry.parts)  # the visual meshes
    assert np.asarray(geometry.poses(np.zeros(arm.n))).shape == (len(geometry.parts), 4, 4)
    with pytest.warns(UserWarning, match="skeleton"):  # meshes not found: a skeleton, said
        assert ArmGeometry(arm).parts[0].name.startswith("link_")


def test_an_arm_without_urdf_is_drawn_as_a_skeleton() -> None:
    arm = ck.Arm.from_model(ur5_model(), "tool0")
    geometry = ArmGeometry(arm)
    assert [p.name.startswith("link_") for p in geometry.parts] == [True] * (arm.n + 1)
    q = np.full(arm.n, 0.3)
    poses = geometry.poses(q)
    data = arm.data()
    pin.framesForwardKinematics(arm.model, data, q)
    last = np.array(data.oMi[arm.model.njoints - 1].translation)
    np.testing.assert_allclose(poses[-1][:3, 3], (last + arm.fk(q)[:3, 3]) / 2.0, atol=1e-12)
    assert np.isfinite(poses).all()


@pytest.mark.parametrize("mesh", [cylinder_mesh(0.02, 0.3), capsule_mesh(0.02, 0.3)])
def test_meshes_are_closed(mesh: tuple[np.ndarray, np.ndarray]) -> None:
    vertices, faces = mesh
    assert faces.min() >= 0 and faces.max() < len(vertices)
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    degenerate = faces[:, 0] == faces[:, 1]
    assert not degenerate.any()
    assert (counts == 2).mean() > 0.9  # the poles of a UV capsule fan out; the rest is closed


def test_play_runs_to_the_end_and_stops(viewer: ck.Viewer, move: ck.Trajectory) -> None:
    assert not viewer.playing and viewer.time == 0.0
    viewer.play(move, speed=2.0)
    assert viewer.playing
    time.sleep(0.6)  # 0.6 s of motion at twice real time
    assert not viewer.playing
    assert viewer.time == pytest.approx(move.duration)


def test_play_loops_and_show_pauses(viewer: ck.Viewer, move: ck.Trajectory) -> None:
    viewer.play(move, speed=3.0, loop=True)
    time.sleep(0.5)
    assert viewer.playing and 0.0 <= viewer.time < move.duration
    viewer.show(np.zeros(4))
    assert not viewer.playing


def test_the_exported_page_is_self_contained(
    viewer: ck.Viewer, move: ck.Trajectory, tmp_path: Path
) -> None:
    page = viewer.save_html(tmp_path / "move.html", move)
    text = page.read_text()
    assert text.startswith("<!") or text.lstrip().lower().startswith("<html")
    embedded = text.split('window.__VISER_EMBED_DATA__="', 1)[1].split('"', 1)[0]
    assert len(base64.b64decode(embedded)) > 1000
    for tag in ("<script", "<link"):
        for piece in text.split(tag)[1:]:
            head = piece.split(">", 1)[0]
            assert 'src="http' not in head and 'href="http' not in head, head


def test_viewer_url_and_repr(viewer: ck.Viewer) -> None:
    assert viewer.url == f"http://127.0.0.1:{viewer.port}"
    assert viewer.port > 0
    assert "Viewer(" in repr(viewer)


@pytest.mark.parametrize(
    ("call", "error", "words"),
    [
        (lambda v, m: v.play("move"), ck.InvalidArgumentError, "trajectory"),
        (lambda v, m: v.play(m, speed=0.0), ck.InvalidArgumentError, "speed"),
        (lambda v, m: v.play(m, loop=1), ck.InvalidArgumentError, "loop"),
        (
            lambda v, m: v.play(ck.sampled_cycloidal(np.zeros((2, 4)), np.ones((2, 4)), 1.0)),
            ck.ShapeError,
            "trajectory",
        ),
        (
            lambda v, m: v.play(ck.sampled_cycloidal(np.zeros(3), np.ones(3), 1.0)),
            ck.InvalidArgumentError,
            "4 joints",
        ),
        (lambda v, m: v.show([0.0, 0.0]), ck.ShapeError, "q"),
        (lambda v, m: v.show([0.0, 0.0, np.nan, 0.0]), ck.NonFiniteError, "q"),
    ],
)
def test_bad_input_is_refused_naming_the_argument(
    viewer: ck.Viewer, move: ck.Trajectory, call: object, error: type[Exception], words: str
) -> None:
    with pytest.raises(error, match=words):
        call(viewer, move)  # type: ignore[operator]


def test_bad_construction(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="arm"):
        ck.Viewer("arm")  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="port"):
        ck.Viewer(arm, port=70000)
    with pytest.raises(ck.InvalidArgumentError, match=r"scene\[1\]"):
        ck.Viewer(arm, [ck.KeepOutBox((0, 0, 0), (1, 1, 1)), {"radius": 1.0}], port=0)


def test_without_viser_the_error_names_the_extra(
    arm: ck.CucumberArm, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "viser", None)
    with pytest.raises(ck.MissingDependency, match=r"pip install cukekin\[view\]"):
        ck.Viewer(arm, port=0)


def test_trajectory_show_returns_the_playing_viewer(
    arm: ck.CucumberArm, move: ck.Trajectory
) -> None:
    viewer = move.show(arm, port=0, block=False)
    try:
        assert isinstance(viewer, ck.Viewer) and viewer.playing
    finally:
        viewer.close()


def test_wait_returns_after_its_timeout_or_once_closed(viewer: ck.Viewer) -> None:
    start = time.monotonic()
    viewer.wait(timeout=0.3)
    assert 0.3 <= time.monotonic() - start < 2.0
    viewer.close()
    viewer.close()  # idempotent
    start = time.monotonic()
    viewer.wait()  # closed: returns at once
    assert time.monotonic() - start < 1.0


def test_every_kind_of_obstacle_is_added_and_framed(arm: ck.CucumberArm) -> None:
    scene = {
        "obstacles": [
            {"p0": [0.7, 0.3, 0.0], "p1": [0.7, 0.3, 1.2], "radius": 0.01, "name": "stem"},
            {"center": [0.6, -0.2, 0.5], "radius": 0.04},
            {"center": [0.5, 0.0, 0.1], "size": [0.1, 0.2, 0.3], "rotation": np.eye(3)},
            {"points": np.random.default_rng(0).uniform(0.4, 0.9, (50, 3)), "radius": 0.005},
            ck.KeepOutHalfSpace(normal=(1, 0, 0), offset=0.95),
            ck.KeepOutBox((0.2, -0.6, 0.0), (0.4, -0.4, 0.2)),
        ],
        "targets": [[0.7, 0.2, 0.67]],
    }
    with ck.Viewer(arm, scene, port=0) as viewer:
        camera = viewer._server.initial_camera
        look_at = np.asarray(camera.look_at)
        # The bounds: the base, the boxes, the cloud, the stem's top (the plane is unbounded).
        assert 0.0 < look_at[2] < 1.2 and -0.6 < look_at[1] < 0.3
        assert np.linalg.norm(np.asarray(camera.position) - look_at) > 1.0


def test_a_urdf_without_visuals_is_drawn_as_a_skeleton(arm: ck.CucumberArm) -> None:
    import re

    bare = ck.Arm.from_urdf(re.sub(r"<visual>.*?</visual>", "", arm.urdf, flags=re.S), "tool")
    geometry = ArmGeometry(bare)
    assert [p.name for p in geometry.parts][-1] == "link_tool"
    assert geometry.poses(np.zeros(4)).shape == (len(geometry.parts), 4, 4)


@pytest.mark.parametrize(
    "host",
    ["999.1.1.1", "no such host", "", 8080, None, "127.0.0.1\0", "192.0.2.1", "fe80::1%nosuchif"],
)
def test_a_host_that_is_no_address_is_refused_at_once(arm: ck.CucumberArm, host: object) -> None:
    start = time.monotonic()
    with pytest.raises(ck.InvalidArgumentError, match="host"):
        ck.Viewer(arm, ck.Scene(), host=host)  # type: ignore[arg-type]
    assert time.monotonic() - start < 1.0  # 999.1.1.1 once waited on DNS


def test_a_camera_frustum_rides_on_the_tool_with_its_image_error(viewer: ck.Viewer) -> None:
    arm = ck.CucumberArm()
    q = ck.look_pose(arm)
    mounted = ck.MountedCamera(ck.default_camera(), arm, ck.default_mount(arm, q))
    fov = mounted.camera.field_of_view[1]
    assert fov == pytest.approx(2 * np.arctan(240 / 600))
    viewer.add_camera(mounted.transform_camera_to_tool, fov=fov, aspect=mounted.camera.aspect)
    handle = viewer._camera[0]  # type: ignore[index]
    assert handle.name == "/tool/camera"
    np.testing.assert_allclose(handle.position, mounted.transform_camera_to_tool[:3, 3])
    seen = mounted.to_camera([0.70, 0.20, 0.67], q)
    viewer.show(q)
    viewer.show_image_error(seen, seen + np.array([0.01, 0.0, 0.0]))
    with pytest.raises(ck.InvalidArgumentError, match="goal"):
        viewer.show_image_error(seen, [0.0, 0.0, -1.0])
    with pytest.raises(ck.InvalidArgumentError, match="fov"):
        viewer.add_camera(np.eye(4), fov=4.0, aspect=1.0)
    with pytest.raises(ck.InvalidArgumentError, match="transform_camera_to_tool"):
        viewer.add_camera(np.ones((4, 4)), fov=1.0, aspect=1.0)


def test_image_error_needs_a_camera(viewer: ck.Viewer) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="add_camera"):
        viewer.show_image_error([0.0, 0.0, 1.0], [0.0, 0.0, 1.0])


def test_a_grazing_image_error_point_is_refused_not_drawn_at_infinity() -> None:
    """z = 1e-300 in front of the lens: its ray met the image plane at inf (an overflow)."""
    from cukekin.view._camera import image_error_segments

    with pytest.raises(ck.InvalidArgumentError, match="seen"):
        image_error_segments([1e10, 0.0, 1e-300], [0.0, 0.0, 1.0], 0.06)
    points, _ = image_error_segments([0.02, 0.0, 0.2], [0.0, 0.01, 0.2], 0.06)
    assert np.isfinite(points).all()
