"""Where the fruit is in the base frame, with its uncertainty: pixel + depth, or two views.

Both estimates carry a first-order covariance: the measurement noise mapped
through the Jacobian of the estimate (pixel + depth), or the inverse of the
Gauss-Newton normal matrix of the reprojection errors (triangulation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_vector, describe, frozen_copy
from ._camera import MAX_DEPTH, MIN_DEPTH
from ._distortion import distortion_jacobian
from ._errors import BehindCameraError
from ._mounted import MountedCamera

__all__ = ["MAX_VIEWS", "MIN_PARALLAX", "FruitEstimate", "locate_fruit", "triangulate_fruit"]

MIN_PARALLAX = np.radians(1.0)
"""[rad] Smallest angle between two views' rays that triangulates (below: nearly parallel)."""
GAUSS_NEWTON_STEPS = 10
MAX_VIEWS = 1000
"""Most views :func:`triangulate_fruit` takes (it compares every pair's rays)."""


@dataclass(frozen=True)
class FruitEstimate:
    """A fruit's position in the base frame and its covariance.

    Attributes:
        position: ``(3,)`` [m].
        covariance: ``(3, 3)`` [m^2], symmetric positive semi-definite.
        reprojection_rms: RMS pixel error of the views [px] (0 for one view).
    """

    position: FloatArray
    covariance: FloatArray
    reprojection_rms: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", as_vector(self.position, "position", 3))
        words = "a symmetric positive semi-definite (3, 3) matrix [m^2]"
        cov = as_float_array(self.covariance, "covariance", expected=words)
        if cov.shape != (3, 3):
            raise ShapeError("covariance", words, f"shape {cov.shape}")
        if not (np.allclose(cov, cov.T, rtol=1e-9, atol=0.0) and (np.diag(cov) >= 0).all()):
            raise InvalidArgumentError("covariance", words, describe(self.covariance))
        object.__setattr__(self, "covariance", frozen_copy(cov))
        rms = as_float(self.reprojection_rms, "reprojection_rms", nonnegative=True, unit="px")
        object.__setattr__(self, "reprojection_rms", rms)

    @property
    def std(self) -> FloatArray:
        """Standard deviations of x, y, z [m], ``(3,)``."""
        return np.sqrt(np.diag(self.covariance))


def _pixel_jacobian(mounted: MountedCamera, local: FloatArray) -> FloatArray:
    """d(normalised ideal xy)/d(u, v), ``(2, 2)``, at camera-frame point ``local``."""
    cam = mounted.camera
    xy = local[:2] / local[2]
    d_distort = distortion_jacobian(xy, cam.coefficients)  # d xy_d / d xy
    out: FloatArray = np.linalg.inv(d_distort) @ np.diag([1.0 / cam.fx, 1.0 / cam.fy])
    return out


def _point_jacobian_q(mounted: MountedCamera, q: FloatArray, point: FloatArray) -> FloatArray:
    """d(point fixed in the camera, base frame)/dq, ``(3, n)``."""
    jac = mounted.arm.jacobian(q)
    lever = point - mounted.arm.fk(q)[:3, 3]
    out: FloatArray = jac[:3] + np.cross(jac[3:].T, lever).T
    return out


def locate_fruit(
    mounted: MountedCamera,
    q: ArrayLike,
    pixel: ArrayLike,
    depth: float,
    *,
    pixel_std: float = 0.5,
    depth_std: float = 1e-3,
    q_std: ArrayLike = 0.0,
) -> FruitEstimate:
    """The fruit's position from one pixel and its depth (an RGB-D camera's reading).

    Args:
        mounted: The camera on the arm.
        q: Joint angles of the view [rad], ``(n,)``.
        pixel: The fruit's pixel ``(u, v)`` [px].
        depth: Its depth along the optical axis [m] > 0.
        pixel_std: Standard deviation of each pixel coordinate [px] >= 0.
        depth_std: Standard deviation of the depth [m] >= 0.
        q_std: Standard deviation of the joint angles [rad], a scalar or ``(n,)``, >= 0.

    Returns:
        A :class:`FruitEstimate`; the covariance is the pixel, depth and joint
        noise mapped to first order.
    """
    if not isinstance(mounted, MountedCamera):
        raise InvalidArgumentError("mounted", "a MountedCamera", describe(mounted))
    angles = mounted.arm.check_q(q)
    if angles.shape != (mounted.arm.n,):
        raise ShapeError("q", f"one configuration ({mounted.arm.n},)", f"shape {angles.shape}")
    uv = as_float_array(pixel, "pixel", last=2)
    if uv.shape != (2,):
        raise ShapeError("pixel", "one pixel (u, v)", f"shape {uv.shape}")
    z = as_float(depth, "depth", positive=True, maximum=MAX_DEPTH, unit="m")
    s_px = as_float(pixel_std, "pixel_std", minimum=0.0, maximum=1e4, unit="px")
    s_z = as_float(depth_std, "depth_std", minimum=0.0, maximum=MAX_DEPTH, unit="m")
    s_q = as_float_array(q_std, "q_std")
    if s_q.shape not in ((), angles.shape):
        raise ShapeError("q_std", f"a scalar or shape {angles.shape} [rad]", f"shape {s_q.shape}")
    s_q = np.broadcast_to(s_q, angles.shape)
    s_z = min(s_z, MAX_DEPTH)
    if not ((s_q >= 0) & (s_q <= 2 * np.pi)).all():
        raise InvalidArgumentError(
            "q_std", "standard deviations from 0 to 2 pi [rad]", repr(s_q.tolist())
        )
    local = mounted.camera.back_project(uv, z)
    pose = mounted.pose(angles)
    rotation = pose[:3, :3]
    point = rotation @ local + pose[:3, 3]
    d_local = np.empty((3, 3))
    d_local[:2, :2] = z * _pixel_jacobian(mounted, local)
    d_local[2, :2] = 0.0
    d_local[:, 2] = local / z
    jm = rotation @ d_local
    jq = _point_jacobian_q(mounted, angles, point)
    cov = jm @ np.diag([s_px**2, s_px**2, s_z**2]) @ jm.T + (jq * s_q**2) @ jq.T
    return FruitEstimate(point, 0.5 * (cov + cov.T))


def triangulate_fruit(
    mounted: MountedCamera, q: ArrayLike, pixels: ArrayLike, *, pixel_std: float = 0.5
) -> FruitEstimate:
    """The fruit's position from two or more views of the moving camera.

    The rays' closest point starts Gauss-Newton on the reprojection errors
    (the maximum-likelihood point under Gaussian pixel noise).

    Args:
        mounted: The camera on the arm.
        q: Joint angles of the views [rad], ``(N, n)``, 2 <= N <= :data:`MAX_VIEWS`.
        pixels: The fruit's pixel in each view [px], ``(N, 2)``.
        pixel_std: Standard deviation of each pixel coordinate [px] > 0.

    Returns:
        A :class:`FruitEstimate` (covariance ``pixel_std^2 (J^T J)^-1``).

    Raises:
        ShapeError: not ``(N, n)`` and ``(N, 2)`` with the same N, 2 to :data:`MAX_VIEWS`.
        InvalidArgumentError: the rays are nearly parallel (the views' angle
            under :data:`MIN_PARALLAX`): move the camera sideways between views.
        BehindCameraError: the rays meet behind a camera.
    """
    if not isinstance(mounted, MountedCamera):
        raise InvalidArgumentError("mounted", "a MountedCamera", describe(mounted))
    angles = mounted.arm.check_q(q)
    uv = as_float_array(pixels, "pixels", last=2)
    if angles.ndim != 2 or uv.shape != (len(angles), 2) or not 2 <= len(angles) <= MAX_VIEWS:
        raise ShapeError(
            "pixels",
            f"(N, 2) pixels for (N, n) configurations, 2 <= N <= MAX_VIEWS = {MAX_VIEWS}",
            f"shapes {uv.shape} and {angles.shape}",
        )
    s_px = as_float(pixel_std, "pixel_std", positive=True, maximum=1e4, unit="px")
    poses = mounted.pose(angles)
    centres = poses[:, :3, 3]
    rays = np.einsum("nij,nj->ni", poses[:, :3, :3], mounted.camera.rays(uv))
    cosines = np.clip(rays @ rays.T, -1.0, 1.0)
    widest = float(np.arccos(cosines.min()))
    if widest < MIN_PARALLAX:
        raise InvalidArgumentError(
            "q",
            f"views whose rays to the fruit cross at {np.degrees(MIN_PARALLAX):g} deg or more "
            "(move the camera sideways between them)",
            f"rays within {np.degrees(widest):.3g} deg",
        )
    projector = np.eye(3) - rays[:, :, None] * rays[:, None, :]  # onto each ray's normal plane
    point = np.linalg.solve(projector.sum(0), np.einsum("nij,nj->i", projector, centres))
    for _ in range(GAUSS_NEWTON_STEPS):
        jac, res = _reprojection(mounted, poses, point, uv)
        step = np.linalg.lstsq(jac, -res, rcond=None)[0]
        point = point + step
        if np.linalg.norm(step) <= 1e-12 * (1.0 + np.linalg.norm(point)):
            break
    jac, res = _reprojection(mounted, poses, point, uv)
    cov = s_px**2 * np.linalg.inv(jac.T @ jac)
    rms = float(np.sqrt(np.mean(res**2)))
    return FruitEstimate(point, 0.5 * (cov + cov.T), rms)


def _reprojection(
    mounted: MountedCamera, poses: FloatArray, point: FloatArray, uv: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Stacked d(pixel)/d(point) ``(2N, 3)`` and pixel residuals ``(2N,)``."""
    rotation_t = np.swapaxes(poses[:, :3, :3], -1, -2)
    local = np.einsum("nij,nj->ni", rotation_t, point - poses[:, :3, 3])
    if not (local[:, 2] > MIN_DEPTH).all():
        k = int(np.argmin(local[:, 2]))
        raise BehindCameraError("pixels", (k,), float(local[k, 2]), MIN_DEPTH)
    cam = mounted.camera
    jac = cam.project_jacobian(local) @ rotation_t
    res = cam.project(local) - uv
    return jac.reshape(-1, 3), res.reshape(-1)
