"""A camera on the tool, drawn by the viewer: its frustum and the image-plane error.

The frustum is a child of the tool frame's node, so it moves with the arm when
the viewer shows or plays a configuration. Camera frame: OpenCV's (z out of the
lens, x right, y down), as viser draws frustums.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import FloatArray
from .._validate import as_float, as_float_array, as_transform, describe
from ._nodes import wxyz

__all__ = ["CAMERA_NODE", "add_camera_frustum", "image_error_segments"]

CAMERA_NODE = "/tool/camera"
"""The frustum's scene node (a child of the tool frame)."""
SEEN_COLOR = (230, 60, 40)  # where the fruit is in the image
GOAL_COLOR = (40, 160, 60)  # where the goal wants it
GRAZING = math.cos(math.radians(89.9))
"""Smallest ``z / |p|`` of a point drawn (its ray then meets the image plane within 573 scales)."""


def add_camera_frustum(
    server: Any, transform_camera_to_tool: Any, fov: float, aspect: float, scale: float
) -> Any:
    """Add the frustum node on the tool frame; return its handle.

    Args:
        server: The viser server.
        transform_camera_to_tool: The hand-eye transform, ``(4, 4)``.
        fov: Vertical field of view [rad], in (0, pi).
        aspect: Width over height, > 0.
        scale: Depth of the drawn image plane [m], > 0.
    """
    x = as_transform(transform_camera_to_tool, "transform_camera_to_tool")
    fov = as_float(fov, "fov", positive=True, maximum=math.pi - 1e-6, unit="rad")
    aspect = as_float(aspect, "aspect", positive=True, maximum=1e3)
    scale = as_float(scale, "scale", positive=True, maximum=10.0, unit="m")
    return server.scene.add_camera_frustum(
        CAMERA_NODE,
        fov=fov,
        aspect=aspect,
        scale=scale,
        thickness=0.002,
        color=(40, 40, 200),
        wxyz=wxyz(x[:3, :3]),
        position=x[:3, 3],
        cast_shadow=False,
        receive_shadow=False,
    )


def image_error_segments(seen: Any, goal: Any, scale: float) -> tuple[FloatArray, FloatArray]:
    """Line segments in the camera frame showing the image error on the frustum's image plane.

    The rays to the fruit and to the goal point, and the segment between where
    they cross the plane ``z = scale`` (the image error, as the camera sees it).

    Args:
        seen: The fruit in the camera frame [m], 3 values, in front of it.
        goal: Where the goal wants it, in the camera frame [m], 3 values, in front of it.
        scale: Depth of the image plane [m].

    Returns:
        ``(points, colors)``: ``(3, 2, 3)`` segment ends [m] and ``(3, 2, 3)`` RGB.
    """
    ends = []
    for value, name in ((seen, "seen"), (goal, "goal")):
        p = as_float_array(value, name, last=3)
        if p.shape != (3,):
            raise ShapeError(name, "a point in the camera frame [m], 3 values", f"shape {p.shape}")
        if not p[2] > GRAZING * np.linalg.norm(p):  # a grazing ray meets the plane at infinity
            raise InvalidArgumentError(
                name,
                "a point in front of the camera, within 89.9 deg of its axis (z > 0)",
                describe(value),
            )
        ends.append(p * (scale / p[2]))
    origin = np.zeros(3)
    points = np.array([[origin, ends[0]], [origin, ends[1]], [ends[0], ends[1]]])
    colors = np.array([[SEEN_COLOR] * 2, [GOAL_COLOR] * 2, [SEEN_COLOR, GOAL_COLOR]], np.float64)
    return points, colors
