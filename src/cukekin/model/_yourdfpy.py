"""The arm's URDF as a yourdfpy scene graph (trimesh viewers and exporters)."""

from __future__ import annotations

from typing import Any

from .._errors import InvalidArgumentError
from ._arm_like import ArmLike

__all__ = ["as_yourdfpy"]


def as_yourdfpy(arm: ArmLike, q: Any = None) -> Any:
    """The arm as a ``yourdfpy.URDF``, for its scene graph and viewers.

    ``urdf.show()`` draws the links' cylinders (with trimesh's viewer);
    ``urdf.scene`` exports to any format trimesh writes.

    Args:
        arm: The arm.
        q: Joint values [rad], shape ``(n,)``, to pose it at; zeros if None.

    Returns:
        A ``yourdfpy.URDF`` parsed from :attr:`urdf` (no meshes to load).
    """
    import io

    import yourdfpy

    robot = yourdfpy.URDF.load(
        io.StringIO(arm.urdf), load_meshes=False, build_collision_scene_graph=False
    )
    if q is not None:
        values = arm.check_q(q)
        if values.shape != (arm.n,):
            raise InvalidArgumentError("q", f"shape ({arm.n},)", f"shape {values.shape}")
        robot.update_cfg(values)
    return robot
