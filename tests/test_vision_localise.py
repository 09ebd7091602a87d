"""The fruit's position from pixel + depth and from two views; covariances by Monte Carlo."""

from __future__ import annotations

import numpy as np
import pytest

import cukekin as ck
from cukekin.vision import (
    BehindCameraError,
    MountedCamera,
    default_camera,
    default_mount,
    locate_fruit,
    triangulate_fruit,
)

ARM = ck.CucumberArm()
FRUIT = np.array([0.70, 0.20, 0.67])
Q = np.asarray(ARM.ik(FRUIT - [0.09, 0.03, 0.0]).q)
MOUNTED = MountedCamera(default_camera(), ARM, default_mount(ARM, Q))


def _seen(q: np.ndarray, point: np.ndarray = FRUIT) -> tuple[np.ndarray, float]:
    local = MOUNTED.to_camera(point, q)
    return MOUNTED.camera.project(local), float(local[2])


def test_pixel_and_depth_give_the_point() -> None:
    pixel, depth = _seen(Q)
    assert MOUNTED.camera.in_image(pixel)
    estimate = locate_fruit(MOUNTED, Q, pixel, depth)
    np.testing.assert_allclose(estimate.position, FRUIT, atol=1e-12)
    assert estimate.covariance.shape == (3, 3)
    np.testing.assert_allclose(estimate.covariance, estimate.covariance.T)
    assert (np.linalg.eigvalsh(estimate.covariance) >= 0).all()


def test_pixel_depth_covariance_matches_monte_carlo() -> None:
    pixel, depth = _seen(Q)
    estimate = locate_fruit(MOUNTED, Q, pixel, depth, pixel_std=1.0, depth_std=2e-3, q_std=1e-3)
    rng = np.random.default_rng(0)
    samples = []
    for _ in range(4000):
        q = Q + rng.normal(0, 1e-3, 4)
        uv = pixel + rng.normal(0, 1.0, 2)
        samples.append(MOUNTED.back_project(uv, depth + rng.normal(0, 2e-3), q))
    empirical = np.cov(np.array(samples).T)
    np.testing.assert_allclose(estimate.std, np.sqrt(np.diag(empirical)), rtol=0.08)


def test_two_views_triangulate_with_covariance() -> None:
    q2 = np.asarray(ARM.ik(FRUIT - [0.08, -0.04, 0.03]).q)
    qs = np.array([Q, q2])
    pixels = np.array([_seen(Q)[0], _seen(q2)[0]])
    exact = triangulate_fruit(MOUNTED, qs, pixels)
    np.testing.assert_allclose(exact.position, FRUIT, atol=1e-9)
    assert exact.reprojection_rms < 1e-6
    rng = np.random.default_rng(1)
    points = np.array(
        [
            triangulate_fruit(MOUNTED, qs, pixels + rng.normal(0, 0.5, (2, 2))).position
            for _ in range(1500)
        ]
    )
    np.testing.assert_allclose(exact.std, points.std(axis=0), rtol=0.12)
    three = triangulate_fruit(
        MOUNTED,
        np.vstack([qs, Q[None] + np.array([0.02, 0, 0, 0])]),
        np.vstack([pixels, _seen(Q + np.array([0.02, 0, 0, 0]))[0]]),
    )
    assert np.linalg.det(three.covariance) < np.linalg.det(exact.covariance)


def test_parallel_views_and_bad_input_are_refused() -> None:
    pixel = _seen(Q)[0]
    with pytest.raises(ck.InvalidArgumentError, match="sideways"):
        triangulate_fruit(MOUNTED, np.array([Q, Q]), np.array([pixel, pixel]))
    with pytest.raises(ck.ShapeError, match="pixels"):
        triangulate_fruit(MOUNTED, Q[None], pixel[None])
    with pytest.raises(ck.InvalidArgumentError, match="depth"):
        locate_fruit(MOUNTED, Q, pixel, -1.0)
    with pytest.raises(ck.InvalidArgumentError, match="pixel_std"):
        locate_fruit(MOUNTED, Q, pixel, 0.2, pixel_std=-1.0)
    with pytest.raises(ck.ShapeError, match="pixel"):
        locate_fruit(MOUNTED, Q, [pixel, pixel], 0.2)
    with pytest.raises(ck.NonFiniteError):
        locate_fruit(MOUNTED, Q, [np.nan, 1.0], 0.2)


def test_rays_meeting_behind_the_camera_are_refused() -> None:
    ideal = MountedCamera(
        ck.vision.PinholeCamera(600.0, 600.0, 320.0, 240.0, 640, 480),
        ARM,
        MOUNTED.transform_camera_to_tool,
    )
    q2 = np.asarray(ARM.ik(FRUIT - [0.03, -0.05, 0.0]).q)
    pose2 = ideal.pose(q2)
    behind = pose2[:3, 3] - 0.03 * pose2[:3, 2]  # 3 cm behind the second camera
    assert ideal.to_camera(behind, Q)[2] > 0  # in front of the first
    p1 = ideal.camera.project(ideal.to_camera(behind, Q))
    p2 = ideal.camera.project(-ideal.to_camera(behind, q2))  # the forward ray on the same line
    with pytest.raises(BehindCameraError, match="pixels"):
        triangulate_fruit(ideal, np.array([Q, q2]), np.array([p1, p2]))
