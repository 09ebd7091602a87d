"""A pinhole camera with radial-tangential distortion.

Camera frame: OpenCV's (z along the optical axis, out of the lens; x to the
right of the image, y down). Pixels: ``(u, v)``, ``u`` along the image's width;
the centre of the top-left pixel is ``(0, 0)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, BoolArray, FloatArray
from .._validate import as_float, as_float_array, as_int, describe
from ._distortion import distort_xy, distortion_jacobian, undistort_normalized
from ._errors import BehindCameraError

__all__ = ["MAX_DEPTH", "MIN_DEPTH", "PinholeCamera"]

MIN_DEPTH = 1e-4
"""[m] Nearest depth a point may have to be projected (0.1 mm in front of the lens)."""
MAX_DEPTH = 1e4
"""[m] Farthest depth a pixel is back-projected to (10 km: no camera of an arm sees farther)."""


def _depths(points: FloatArray, name: str) -> FloatArray:
    z = points[..., 2]
    bad = ~(z > MIN_DEPTH)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        raise BehindCameraError(name, index, float(z[index]), MIN_DEPTH)
    return z


def _require_finite(values: FloatArray, trailing: int, expected: str) -> None:
    """Refuse a result that overflowed (points far off the optical axis), naming the index.

    Args:
        values: Per-point results, ``(..., *item)`` with ``trailing`` item axes.
        trailing: How many trailing axes one point's result has.
        expected: What the points should be, in words.
    """
    if np.isfinite(values.sum()):  # one pass, no mask: the common case
        return
    bad = ~np.isfinite(values).all(axis=tuple(range(-trailing, 0)))
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        raise InvalidArgumentError("points", expected, f"a point at index {index}")


@dataclass(frozen=True)
class PinholeCamera:
    """Pinhole intrinsics and OpenCV's five distortion coefficients.

    Attributes:
        fx: Focal length along u [px] > 0.
        fy: Focal length along v [px] > 0.
        cx: Principal point's u [px].
        cy: Principal point's v [px].
        width: Image width [px] >= 1.
        height: Image height [px] >= 1.
        distortion: ``(k1, k2, p1, p2, k3)`` (OpenCV's order), each within
            +-1e3; zeros for an ideal lens.

    Raises:
        InvalidArgumentError: a focal length not > 0, a size not a positive
            integer, a coefficient not finite or out of range, or a
            distortion that folds over inside the image (no inverse there).
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    distortion: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        values = {
            "fx": as_float(self.fx, "fx", positive=True, maximum=1e7, unit="px"),
            "fy": as_float(self.fy, "fy", positive=True, maximum=1e7, unit="px"),
            "cx": as_float(self.cx, "cx", minimum=-1e7, maximum=1e7, unit="px"),
            "cy": as_float(self.cy, "cy", minimum=-1e7, maximum=1e7, unit="px"),
            "width": as_int(self.width, "width", minimum=1, maximum=1 << 20),
            "height": as_int(self.height, "height", minimum=1, maximum=1 << 20),
        }
        for key, value in values.items():
            object.__setattr__(self, key, value)
        words = "5 coefficients (k1, k2, p1, p2, k3), each within +-1e3"
        coeffs = as_float_array(self.distortion, "distortion", expected=words)
        if coeffs.shape != (5,) or not (np.abs(coeffs) <= 1e3).all():
            raise InvalidArgumentError("distortion", words, describe(self.distortion))
        k1, k2, p1, p2, k3 = (float(c) for c in coeffs)
        object.__setattr__(self, "distortion", (k1, k2, p1, p2, k3))
        corners = np.array([[0, 0], [self.width - 1, 0], [0, self.height - 1]], np.float64)
        corners = np.vstack([corners, [[self.width - 1, self.height - 1]]])
        _, good = undistort_normalized(self._distorted_normalized(corners), self.coefficients)
        if not good.all():
            raise InvalidArgumentError(
                "distortion",
                "a distortion that can be inverted over the whole image (it folds over "
                "at a corner: check the coefficients' signs and units)",
                describe(self.distortion),
            )

    @property
    def coefficients(self) -> FloatArray:
        """``(k1, k2, p1, p2, k3)`` as an array, shape ``(5,)``."""
        return np.array(self.distortion)

    @property
    def field_of_view(self) -> tuple[float, float]:
        """Horizontal and vertical field of view of the ideal pinhole [rad] (across the image)."""
        return (
            2.0 * math.atan(self.width / (2.0 * self.fx)),
            2.0 * math.atan(self.height / (2.0 * self.fy)),
        )

    @property
    def aspect(self) -> float:
        """Image width over height."""
        return self.width / self.height

    @property
    def matrix(self) -> FloatArray:
        """The intrinsic matrix K, shape ``(3, 3)`` (OpenCV's ``cameraMatrix``)."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def _distorted_normalized(self, pixels: FloatArray) -> FloatArray:
        return np.stack(
            [(pixels[..., 0] - self.cx) / self.fx, (pixels[..., 1] - self.cy) / self.fy], -1
        )

    def project(self, points: ArrayLike) -> FloatArray:
        """Pixels of points given in the camera frame.

        Args:
            points: Points in the camera frame [m], shape ``(..., 3)``.

        Returns:
            Pixels ``(u, v)`` [px], shape ``(..., 2)`` (inside the image or not:
            see :meth:`in_image`).

        Raises:
            BehindCameraError: a point's depth is not > :data:`MIN_DEPTH`
                (the message names its index).
            ShapeError, NonFiniteError, InvalidArgumentError: ``points`` is not
                finite real numbers of shape ``(..., 3)``, or a point so far off
                the optical axis that its pixel overflows.
        """
        p = as_float_array(points, "points", last=3)
        out = self._project(p, _depths(p, "points"))
        _require_finite(out, 1, "points the lens model can project (its pixels overflow)")
        return out

    def _project(self, p: FloatArray, z: FloatArray) -> FloatArray:
        """:meth:`project` of points in front, ``z`` their depths; unchecked (inf far off axis)."""
        inverse = 1.0 / z
        with np.errstate(over="ignore", invalid="ignore"):  # far off axis: refused or masked
            xd, yd = distort_xy(p[..., 0] * inverse, p[..., 1] * inverse, self.coefficients)
            out = np.empty((*p.shape[:-1], 2))
            np.multiply(xd, self.fx, out=out[..., 0])
            np.multiply(yd, self.fy, out=out[..., 1])
        out[..., 0] += self.cx
        out[..., 1] += self.cy
        return out

    def project_jacobian(self, points: ArrayLike) -> FloatArray:
        """Derivative of :meth:`project` by the point [px/m], shape ``(..., 2, 3)``.

        Args:
            points: Points in the camera frame [m], shape ``(..., 3)``.

        Raises:
            BehindCameraError: a point is not in front of the camera.
        """
        p = as_float_array(points, "points", last=3)
        z = _depths(p, "points")
        with np.errstate(over="ignore", invalid="ignore"):
            xy = p[..., :2] / z[..., None]
            d_norm = np.zeros((*p.shape[:-1], 2, 3))
            d_norm[..., 0, 0] = d_norm[..., 1, 1] = 1.0 / z
            d_norm[..., :, 2] = -xy / z[..., None]
            chain = distortion_jacobian(xy, self.coefficients) @ d_norm
            out: FloatArray = np.array([[self.fx], [self.fy]]) * chain
        _require_finite(out, 2, "points whose projection's derivative is finite (not far off axis)")
        return out

    def normalized(self, pixels: ArrayLike) -> FloatArray:
        """Ideal normalised coordinates ``(X/Z, Y/Z)`` of pixels (undistorted).

        Args:
            pixels: Pixels ``(u, v)`` [px], shape ``(..., 2)``.

        Returns:
            Shape ``(..., 2)``.

        Raises:
            InvalidArgumentError: a pixel where the distortion folds over (far
                outside the image); the message names its index.
        """
        uv = as_float_array(pixels, "pixels", last=2)
        xy, good = undistort_normalized(self._distorted_normalized(uv), self.coefficients)
        if not good.all():
            index = tuple(int(i) for i in np.argwhere(~good)[0])
            raise InvalidArgumentError(
                "pixels",
                "pixels where the lens distortion can be inverted (within the image and "
                "somewhat beyond)",
                f"{uv[index].tolist()} at index {index}",
            )
        return xy

    def rays(self, pixels: ArrayLike) -> FloatArray:
        """Unit directions of the rays through pixels, in the camera frame, ``(..., 3)``.

        Args:
            pixels: Pixels ``(u, v)`` [px], shape ``(..., 2)``.
        """
        xy = self.normalized(pixels)
        ray = np.concatenate([xy, np.ones((*xy.shape[:-1], 1))], axis=-1)
        out: FloatArray = ray / np.linalg.norm(ray, axis=-1, keepdims=True)
        return out

    def back_project(self, pixels: ArrayLike, depth: ArrayLike) -> FloatArray:
        """Points in the camera frame seen at pixels, at a depth along the optical axis.

        Args:
            pixels: Pixels ``(u, v)`` [px], shape ``(..., 2)``.
            depth: Depth Z [m] (along the optical axis, not along the ray), above
                :data:`MIN_DEPTH` and at most :data:`MAX_DEPTH`, broadcast against
                ``pixels``' leading axes.

        Returns:
            Points [m], shape ``(..., 3)``.

        Raises:
            InvalidArgumentError: a depth out of range.
            ShapeError: depths that do not broadcast against the pixels.
        """
        xy = self.normalized(pixels)
        z = as_float_array(depth, "depth")
        if not ((z > MIN_DEPTH) & (z <= MAX_DEPTH)).all():
            raise InvalidArgumentError(
                "depth", f"depths from {MIN_DEPTH:g} to {MAX_DEPTH:g} m", describe(depth)
            )
        try:
            xy, z = np.broadcast_arrays(xy, z[..., None])
        except ValueError:
            raise ShapeError(
                "depth", f"depths broadcastable to the pixels' {xy.shape[:-1]}", f"shape {z.shape}"
            ) from None
        return np.concatenate([xy * z, z[..., :1]], axis=-1)

    def in_view(self, points: ArrayLike) -> BoolArray:
        """Whether camera-frame points are in front of the camera and imaged inside it, ``(...)``.

        A point far off the optical axis, beyond where the distortion folds
        over, can project into the image (a ghost): it counts as out of view,
        like every point whose pixel does not back-project onto its own ray.

        Args:
            points: Points in the camera frame [m], shape ``(..., 3)``.
        """
        local = as_float_array(points, "points", last=3)
        front = local[..., 2] > MIN_DEPTH
        safe = np.where(front[..., None], local, [0.0, 0.0, 1.0])
        pixels = self._project(safe, safe[..., 2])
        inside: BoolArray = np.array(front & self.in_image(pixels))
        flat = inside.reshape(-1)  # a view, 0-d included
        if flat.any() and np.any(self.coefficients):
            seen = safe.reshape(-1, 3)[flat]
            ideal = seen[:, :2] / seen[:, 2:]
            back, good = undistort_normalized(
                self._distorted_normalized(pixels.reshape(-1, 2)[flat]), self.coefficients
            )
            scale = 1.0 + np.abs(ideal).max(axis=-1)
            flat[flat] = good & (np.abs(back - ideal).max(axis=-1) <= 1e-9 * scale)
        return inside if inside.ndim else inside[()]

    def in_image(self, pixels: ArrayLike) -> BoolArray:
        """Whether pixels lie inside the image (centres ``-0.5 .. width - 0.5``), ``(...)``.

        Args:
            pixels: Pixels ``(u, v)`` [px], shape ``(..., 2)``.
        """
        uv = as_float_array(pixels, "pixels", last=2, finite=False)
        inside: BoolArray = (
            (uv[..., 0] >= -0.5)
            & (uv[..., 0] <= self.width - 0.5)
            & (uv[..., 1] >= -0.5)
            & (uv[..., 1] <= self.height - 0.5)
        )
        return inside
