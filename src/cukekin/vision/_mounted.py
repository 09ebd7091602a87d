"""A camera on an arm's tool (eye-in-hand): its pose, and its views, from the arm's FK."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, BoolArray, FloatArray
from .._validate import as_float_array, as_transform, describe
from ..model import Arm
from ._camera import PinholeCamera

__all__ = ["MountedCamera"]


def _broadcast(batch: tuple[int, ...], configurations: tuple[int, ...], name: str) -> None:
    """Refuse a batch that does not broadcast against the configurations' batch."""
    try:
        np.broadcast_shapes(batch, configurations)
    except ValueError:
        raise ShapeError(
            name,
            f"a batch that broadcasts against the configurations' {configurations}",
            f"batch shape {batch}",
        ) from None


@dataclass(frozen=True, eq=False)
class MountedCamera:
    """A camera on an arm's tool (eye-in-hand): its pose comes from the arm's FK.

    Attributes:
        camera: The intrinsics.
        arm: Any :class:`~cukekin.Arm` (the :class:`~cukekin.CucumberArm` too).
        transform_camera_to_tool: The hand-eye transform X, shape ``(4, 4)``:
            maps camera-frame coordinates to tool-frame coordinates [m].
    """

    camera: PinholeCamera
    arm: Arm
    transform_camera_to_tool: FloatArray

    def __post_init__(self) -> None:
        if not isinstance(self.camera, PinholeCamera):
            raise InvalidArgumentError("camera", "a PinholeCamera", describe(self.camera))
        if not isinstance(self.arm, Arm):
            raise InvalidArgumentError(
                "arm", "an Arm (e.g. cukekin.CucumberArm())", describe(self.arm)
            )
        x = as_transform(self.transform_camera_to_tool, "transform_camera_to_tool")
        object.__setattr__(self, "transform_camera_to_tool", x)

    def pose(self, q: ArrayLike) -> FloatArray:
        """``transform_camera_to_base`` at joint angles ``q``: ``fk(q) @ X``.

        Args:
            q: Joint angles [rad], shape ``(n,)`` or ``(..., n)``.

        Returns:
            Shape ``(4, 4)`` or ``(..., 4, 4)``.
        """
        out: FloatArray = self.arm.fk(q) @ self.transform_camera_to_tool
        return out

    def to_camera(self, points: ArrayLike, q: ArrayLike) -> FloatArray:
        """Base-frame points in the camera frame at ``q`` [m], ``(..., 3)`` (broadcast).

        Args:
            points: Points in the base frame [m], shape ``(..., 3)``.
            q: Joint angles [rad], ``(n,)`` or ``(..., n)``.
        """
        p = as_float_array(points, "points", last=3)
        pose = self.pose(q)
        _broadcast(p.shape[:-1], pose.shape[:-2], "points")
        rotation, origin = pose[..., :3, :3], pose[..., :3, 3]
        out: FloatArray = np.einsum("...ji,...j->...i", rotation, p - origin)
        return out

    def project(self, points: ArrayLike, q: ArrayLike) -> FloatArray:
        """Pixels of base-frame points seen from the camera at ``q``, ``(..., 2)``.

        Args:
            points: Points in the base frame [m], shape ``(..., 3)``.
            q: Joint angles [rad], ``(n,)`` or ``(..., n)`` (broadcast against the points).

        Raises:
            BehindCameraError: a point is not in front of the camera.
        """
        return self.camera.project(self.to_camera(points, q))

    def in_view(self, points: ArrayLike, q: ArrayLike) -> BoolArray:
        """Whether each point is in front of the camera and inside its image, ``(...)``.

        Args:
            points: Points in the base frame [m], shape ``(..., 3)``.
            q: Joint angles [rad], ``(n,)`` or ``(..., n)``.
        """
        return self.camera.in_view(self.to_camera(points, q))

    def back_project(self, pixels: ArrayLike, depth: ArrayLike, q: ArrayLike) -> FloatArray:
        """Base-frame points seen at pixels with a depth, from the camera at ``q``, ``(..., 3)``.

        Args:
            pixels: Pixels [px], shape ``(..., 2)``.
            depth: Depth along the optical axis [m] > 0, broadcast against the pixels.
            q: Joint angles [rad], ``(n,)`` or ``(..., n)``.
        """
        local = self.camera.back_project(pixels, depth)
        pose = self.pose(q)
        _broadcast(local.shape[:-1], pose.shape[:-2], "pixels")
        out: FloatArray = np.einsum("...ij,...j->...i", pose[..., :3, :3], local) + pose[..., :3, 3]
        return out
