"""The camera model: projection against an independent formula and OpenCV, round trips, mounting."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin.vision import BehindCameraError, MountedCamera, PinholeCamera, default_camera

cv2 = pytest.importorskip("cv2")

CAMERA = default_camera()
STRONG = PinholeCamera(500.0, 520.0, 330.0, 250.0, 640, 480, (-0.3, 0.12, 2e-3, -1e-3, -0.02))


def independent_projection(camera: PinholeCamera, p: np.ndarray) -> np.ndarray:
    """The pinhole and Brown-Conrady formula written out, one point at a time."""
    k1, k2, p1, p2, k3 = camera.distortion
    out = []
    for X, Y, Z in p.reshape(-1, 3):
        x, y = X / Z, Y / Z
        r2 = x**2 + y**2
        radial = 1 + k1 * r2 + k2 * r2**2 + k3 * r2**3
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x**2)
        yd = y * radial + p1 * (r2 + 2 * y**2) + 2 * p2 * x * y
        out.append([camera.fx * xd + camera.cx, camera.fy * yd + camera.cy])
    return np.array(out).reshape(*p.shape[:-1], 2)


def points_in_view(rng: np.random.Generator, n: int, camera: PinholeCamera) -> np.ndarray:
    uv = rng.uniform([0, 0], [camera.width - 1, camera.height - 1], (n, 2))
    return camera.back_project(uv, rng.uniform(0.05, 3.0, n))


@pytest.mark.parametrize("camera", [CAMERA, STRONG])
def test_projection_matches_formula_and_opencv(camera: PinholeCamera) -> None:
    p = points_in_view(np.random.default_rng(1), 500, camera)
    ours = camera.project(p)
    np.testing.assert_allclose(ours, independent_projection(camera, p), rtol=0, atol=1e-9)
    theirs, _ = cv2.projectPoints(p, np.zeros(3), np.zeros(3), camera.matrix, camera.coefficients)
    np.testing.assert_allclose(ours, theirs[:, 0], rtol=0, atol=1e-7)


@pytest.mark.parametrize("camera", [CAMERA, STRONG])
def test_undistortion_matches_opencv_and_inverts(camera: PinholeCamera) -> None:
    rng = np.random.default_rng(2)
    uv = rng.uniform([0, 0], [camera.width - 1, camera.height - 1], (400, 2))
    ours = camera.normalized(uv)
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-14)
    theirs = cv2.undistortPoints(uv[:, None], camera.matrix, camera.coefficients, criteria=criteria)
    np.testing.assert_allclose(ours, theirs[:, 0], atol=1e-8)
    # and ours re-distorts to the pixel to float precision
    again = camera.project(np.concatenate([ours, np.ones((400, 1))], axis=1))
    np.testing.assert_allclose(again, uv, rtol=0, atol=1e-9)


@settings(deadline=None, max_examples=200)
@given(
    u=st.floats(0.0, 639.0),
    v=st.floats(0.0, 479.0),
    z=st.floats(0.01, 50.0),
    strong=st.booleans(),
)
def test_back_project_round_trip(u: float, v: float, z: float, strong: bool) -> None:
    camera = STRONG if strong else CAMERA
    point = camera.back_project([u, v], z)
    assert point[2] == pytest.approx(z, rel=1e-15)
    np.testing.assert_allclose(camera.project(point), [u, v], rtol=0, atol=1e-8)
    ray = camera.rays([u, v])
    assert np.linalg.norm(ray) == pytest.approx(1.0)
    np.testing.assert_allclose(ray * np.linalg.norm(point), point, atol=1e-9 * z)


@pytest.mark.parametrize("shape", [(), (1,), (3, 5)])
def test_batch_shapes(shape: tuple[int, ...]) -> None:
    p = points_in_view(np.random.default_rng(3), max(1, math.prod(shape)), CAMERA).reshape(
        *shape, 3
    )
    uv = CAMERA.project(p)
    assert uv.shape == (*shape, 2)
    assert CAMERA.project_jacobian(p).shape == (*shape, 2, 3)
    assert CAMERA.in_image(uv).shape == shape
    np.testing.assert_allclose(CAMERA.back_project(uv, p[..., 2]), p, atol=1e-9)


def test_project_jacobian_against_finite_differences() -> None:
    p = points_in_view(np.random.default_rng(4), 20, STRONG)
    jac = STRONG.project_jacobian(p)
    h = 1e-7
    for k in range(3):
        d = np.zeros(3)
        d[k] = h
        numeric = (STRONG.project(p + d) - STRONG.project(p - d)) / (2 * h)
        np.testing.assert_allclose(jac[..., k], numeric, rtol=1e-5, atol=1e-3)


def test_behind_camera_is_refused_naming_the_point() -> None:
    p = np.array([[0.0, 0.0, 1.0], [0.1, 0.0, -0.5], [0.0, 0.0, 0.0]])
    with pytest.raises(BehindCameraError, match=r"points: .*depth -0.5 m at index \(1,\)") as info:
        CAMERA.project(p)
    assert info.value.index == (1,) and info.value.depth == -0.5
    assert isinstance(info.value, ck.CukekinError)
    with pytest.raises(BehindCameraError):
        CAMERA.project_jacobian([0.0, 0.0, 0.0])
    with pytest.raises(ck.InvalidArgumentError, match="depth"):
        CAMERA.back_project([1.0, 2.0], 0.0)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"fx": 0.0}, "fx"),
        ({"fy": -1.0}, "fy"),
        ({"fx": math.nan}, "fx"),
        ({"width": 0}, "width"),
        ({"height": 2.5}, "height"),
        ({"distortion": (0.1, 0.2)}, "distortion"),
        ({"distortion": (math.inf, 0, 0, 0, 0)}, "distortion"),
        ({"distortion": (-3.0, 0.0, 0.0, 0.0, 0.0)}, "distortion"),  # folds over in the corners
        ({"distortion": "abcde"}, "distortion"),
    ],
)
def test_bad_intrinsics_are_refused(kwargs: dict[str, object], argument: str) -> None:
    base: dict[str, object] = {
        "fx": 600.0,
        "fy": 600.0,
        "cx": 320.0,
        "cy": 240.0,
        "width": 640,
        "height": 480,
    }
    base.update(kwargs)
    with pytest.raises(ck.InvalidArgumentError, match=argument):
        PinholeCamera(**base)  # type: ignore[arg-type]


def test_hostile_arrays() -> None:
    with pytest.raises(ck.NonFiniteError):
        CAMERA.project([0.0, math.nan, 1.0])
    with pytest.raises(ck.ShapeError):
        CAMERA.project(np.ones((4, 2)))
    with pytest.raises(ck.InvalidArgumentError):
        CAMERA.project("points")
    assert CAMERA.project(np.empty((0, 3))).shape == (0, 2)
    p = points_in_view(np.random.default_rng(5), 10, CAMERA)
    strided = np.asfortranarray(np.repeat(p, 2, axis=0)[::2])
    np.testing.assert_allclose(CAMERA.project(strided), CAMERA.project(p))
    np.testing.assert_allclose(
        CAMERA.project(p.astype(np.float32)),
        CAMERA.project(p.astype(np.float32).astype(np.float64)),
    )
    with pytest.raises(ck.InvalidArgumentError, match="pixels"):
        CAMERA.normalized([1e9, 1e9])  # far beyond where the lens model folds


def _mount() -> np.ndarray:
    x = np.eye(4)
    x[:3, :3] = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    x[:3, 3] = [-0.1, 0.0, 0.05]
    return x


@pytest.mark.parametrize("robot", ["cucumber", "ur5"])
def test_mounted_camera_follows_fk_and_matches_opencv(robot: str) -> None:
    if robot == "cucumber":
        arm: ck.Arm = ck.CucumberArm()
    else:
        from tests.robots import robot_arm

        arm = robot_arm("ur5")
    mounted = MountedCamera(CAMERA, arm, _mount())
    rng = np.random.default_rng(6)
    q = rng.uniform(np.maximum(arm.lower, -2), np.minimum(arm.upper, 2), (7, arm.n))
    pose = mounted.pose(q)
    np.testing.assert_allclose(pose, arm.fk(q) @ _mount(), atol=1e-15)
    for k in range(len(q)):
        local = points_in_view(rng, 30, CAMERA)
        world = local @ pose[k, :3, :3].T + pose[k, :3, 3]
        uv = mounted.project(world, q[k])
        base_to_cam = np.linalg.inv(pose[k])
        rvec, _ = cv2.Rodrigues(base_to_cam[:3, :3])
        theirs, _ = cv2.projectPoints(
            world, rvec, base_to_cam[:3, 3], CAMERA.matrix, CAMERA.coefficients
        )
        np.testing.assert_allclose(uv, theirs[:, 0], atol=1e-6)
        np.testing.assert_allclose(mounted.back_project(uv, local[:, 2], q[k]), world, atol=1e-9)
        assert mounted.in_view(world, q[k]).all()
        assert not mounted.in_view(2 * pose[k, :3, 3] - world, q[k]).any()  # mirrored behind
    # one point seen from a batch of configurations broadcasts
    assert mounted.in_view(np.zeros(3), q).shape == (7,)


def test_mounted_camera_is_checked() -> None:
    arm = ck.CucumberArm()
    with pytest.raises(ck.InvalidArgumentError, match="transform_camera_to_tool"):
        MountedCamera(CAMERA, arm, np.eye(4) * 2)
    with pytest.raises(ck.InvalidArgumentError, match="arm"):
        MountedCamera(CAMERA, "arm", np.eye(4))  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="camera"):
        MountedCamera(None, arm, np.eye(4))  # type: ignore[arg-type]
    mounted = MountedCamera(CAMERA, arm, np.eye(4))
    assert not mounted.transform_camera_to_tool.flags.writeable
