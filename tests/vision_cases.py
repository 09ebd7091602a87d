"""Simulated hand-eye data for the vision tests and benchmarks: poses, a checkerboard, noise."""

from __future__ import annotations

from typing import Any

import numpy as np

from cukekin.vision import PinholeCamera
from cukekin.vision._rotation import exp_so3, log_so3


def rigid(rotation_vector: Any, translation: Any) -> np.ndarray:
    out = np.zeros((*np.shape(rotation_vector)[:-1], 4, 4))
    out[..., :3, :3] = exp_so3(np.asarray(rotation_vector, np.float64))
    out[..., :3, 3] = translation
    out[..., 3, 3] = 1.0
    return out


def board(rows: int = 6, cols: int = 8, square: float = 0.025) -> np.ndarray:
    """Checkerboard corners in the target frame [m], ``(rows * cols, 3)``, centred."""
    i, j = np.meshgrid(np.arange(cols), np.arange(rows))
    pts = np.stack([(i - (cols - 1) / 2) * square, (j - (rows - 1) / 2) * square, 0 * i], -1)
    return pts.reshape(-1, 3).astype(np.float64)


def hand_eye_case(seed: int, n: int = 20, *, setup: str = "eye-in-hand") -> dict[str, np.ndarray]:
    """True X, and ``n`` tool poses and board poses in view 0.35-0.55 m from the camera.

    Eye-in-hand: X = camera -> tool, the board fixed in the room. Eye-to-hand:
    X = camera -> base, the board on the tool.
    """
    rng = np.random.default_rng(seed)
    x = rigid(rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.05)
    fixed = rigid(np.array([np.pi, 0.0, 0.0]) + rng.normal(size=3) * 0.05, [0.6, 0.0, 0.0])
    views = rigid(
        rng.normal(size=(n, 3)) * 0.35,
        np.column_stack([rng.normal(size=(n, 2)) * 0.05, rng.uniform(0.35, 0.55, n)]),
    )  # transform_target_to_camera
    if setup == "eye-in-hand":  # fixed: the board in the base frame
        tools = fixed @ np.linalg.inv(views) @ np.linalg.inv(x)
    else:  # fixed: the board in the tool frame; x: the camera in the base frame
        tools = x @ views @ np.linalg.inv(fixed)
    return {"x": x, "tools": tools, "targets": views}


def with_pose_noise(
    poses: np.ndarray, rotation: float, translation: float, rng: np.random.Generator
) -> np.ndarray:
    noise = rigid(
        rng.normal(size=(len(poses), 3)) * rotation, rng.normal(size=(len(poses), 3)) * translation
    )
    out: np.ndarray = poses @ noise
    return out


def observed_by_pnp(
    camera: PinholeCamera, targets: np.ndarray, pixel_std: float, rng: np.random.Generator
) -> np.ndarray:
    """The board's poses as a camera sees them: corners projected, noise added, OpenCV's PnP."""
    import cv2

    corners = board()
    out = []
    for view in targets:
        local = corners @ view[:3, :3].T + view[:3, 3]
        uv = camera.project(local) + rng.normal(0.0, pixel_std, (len(corners), 2))
        ok, rvec, tvec = cv2.solvePnP(
            corners, uv, camera.matrix, camera.coefficients, flags=cv2.SOLVEPNP_ITERATIVE
        )
        assert ok
        pose = np.eye(4)
        pose[:3, :3] = cv2.Rodrigues(rvec)[0]
        pose[:3, 3] = tvec[:, 0]
        out.append(pose)
    return np.array(out)


def pose_errors(estimate: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """Rotation [rad] and translation [m] error of an estimated transform."""
    rot = float(np.linalg.norm(log_so3(estimate[:3, :3] @ truth[:3, :3].T)))
    return rot, float(np.linalg.norm(estimate[:3, 3] - truth[:3, 3]))


def opencv_hand_eye(
    tools: np.ndarray, targets: np.ndarray, method: int, setup: str = "eye-in-hand"
) -> np.ndarray:
    import cv2

    g = tools if setup == "eye-in-hand" else np.linalg.inv(tools)
    r, t = cv2.calibrateHandEye(  # type: ignore[call-overload]
        g[:, :3, :3], g[:, :3, 3], targets[:, :3, :3], targets[:, :3, 3], method=method
    )
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = r, t[:, 0]
    return out
