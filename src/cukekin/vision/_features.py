"""Servo features of a point and their interaction matrices (camera twist -> feature rate).

A camera twist ``(v, w)`` is in camera axes: ``v`` the velocity of the camera's
origin [m/s], ``w`` its angular velocity [rad/s]. A point fixed in the world,
at ``P = (X, Y, Z)`` in the camera frame, moves in that frame as
``dP/dt = -v - w x P``.

* Position-based (PBVS): the feature is ``P`` itself; ``L = [-I, [P]x]``.
* Image-based (IBVS): ``(x, y, log Z)`` with ``x = X/Z, y = Y/Z`` the ideal
  (undistorted) normalised image coordinates; the classic point rows
  (Chaumette and Hutchinson 2006, Eq. 11) and ``d(log Z)/dt = -v_z/Z - y w_x + x w_y``.
  A single point gives two image rows, so its depth makes the third (the
  arm's three free rates need three).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_vector, describe
from ._camera import MIN_DEPTH
from ._errors import BehindCameraError
from ._mounted import MountedCamera
from ._rotation import skew

__all__ = ["ServoMode", "camera_jacobian", "feature", "interaction_matrix", "point_of_feature"]

ServoMode = Literal["pbvs", "ibvs"]
"""Position-based or image-based visual servoing."""


def feature(mode: ServoMode, point_camera: FloatArray) -> FloatArray:
    """The feature vector of a camera-frame point [m], ``(3,)``.

    Args:
        mode: ``"pbvs"`` (the point [m]) or ``"ibvs"`` (``x``, ``y``, ``log Z``).
        point_camera: The point in the camera frame, ``(3,)``, in front of it.
    """
    if mode == "pbvs":
        return np.array(point_camera, dtype=np.float64)
    x, y, z = (float(v) for v in point_camera)
    return np.array([x / z, y / z, np.log(z)])


def point_of_feature(mode: ServoMode, s: FloatArray) -> FloatArray:
    """The camera-frame point [m] of a feature vector, ``(3,)`` (inverse of :func:`feature`).

    Args:
        mode: The feature's kind.
        s: The feature, ``(3,)``.
    """
    if mode == "pbvs":
        return np.array(s, dtype=np.float64)
    z = float(np.exp(s[2]))
    return np.array([s[0] * z, s[1] * z, z])


def interaction_matrix(mode: ServoMode, point_camera: ArrayLike) -> FloatArray:
    """``L``, the feature's rate per camera twist ``(v, w)``, shape ``(3, 6)``.

    Args:
        mode: ``"pbvs"`` or ``"ibvs"``.
        point_camera: The point in the camera frame [m], ``(3,)`` (for IBVS its
            depth may be an estimate: it only scales the translation columns).
    """
    if not isinstance(mode, str) or mode not in ("pbvs", "ibvs"):
        raise InvalidArgumentError("mode", "'pbvs' or 'ibvs'", describe(mode))
    p = as_vector(point_camera, "point_camera", 3, expected="a point in the camera frame [m]")
    if not p[2] > MIN_DEPTH:
        raise BehindCameraError("point_camera", (), float(p[2]), MIN_DEPTH)
    if mode == "pbvs":
        return np.hstack([-np.eye(3), skew(p)])
    x, y, z = p[0] / p[2], p[1] / p[2], p[2]
    return np.array(
        [
            [-1.0 / z, 0.0, x / z, x * y, -(1.0 + x * x), y],
            [0.0, -1.0 / z, y / z, 1.0 + y * y, -x * y, -x],
            [0.0, 0.0, -1.0 / z, -y, x, 0.0],
        ]
    )


def camera_jacobian(mounted: MountedCamera, q: ArrayLike) -> FloatArray:
    """The camera's twist in camera axes per joint rate, shape ``(6, nv)``.

    From the tool-point Jacobian in base axes (``arm.jacobian``): the camera's
    origin moves at ``v_tool + w x (c - p_tool)``; both rows are then turned
    into camera axes.

    Args:
        mounted: The camera on the arm (its hand-eye transform: a model, it may be off).
        q: Joint angles [rad], ``(n,)``.
    """
    if not isinstance(mounted, MountedCamera):
        raise InvalidArgumentError("mounted", "a MountedCamera", describe(mounted))
    angles = mounted.arm.check_q(q)
    if angles.shape != (mounted.arm.n,):
        raise ShapeError("q", f"one configuration ({mounted.arm.n},)", f"shape {angles.shape}")
    jac = mounted.arm.jacobian(angles)
    tool = mounted.arm.fk(angles)
    pose = tool @ mounted.transform_camera_to_tool
    lever = pose[:3, 3] - tool[:3, 3]
    linear = jac[:3] + np.cross(jac[3:].T, lever).T
    rt = pose[:3, :3].T
    return np.vstack([rt @ linear, rt @ jac[3:]])
