"""The arm's URDF as a yourdfpy scene graph (trimesh viewers and exporters)."""

from __future__ import annotations

from typing import Any

from .._typing import FloatArray

__all__ = ["as_yourdfpy"]


def as_yourdfpy(urdf: str, q: FloatArray | None) -> Any:
    """The URDF text as a ``yourdfpy.URDF`` (what :meth:`cukekin.Arm.as_yourdfpy` returns).

    Args:
        urdf: The URDF text.
        q: Checked joint values [rad], shape ``(n,)``, to pose it at; zeros if None.

    Returns:
        A ``yourdfpy.URDF`` parsed from ``urdf`` (no meshes to load).
    """
    import io

    import yourdfpy

    robot = yourdfpy.URDF.load(
        io.StringIO(urdf), load_meshes=False, build_collision_scene_graph=False
    )
    if q is not None:
        robot.update_cfg(q)
    return robot
