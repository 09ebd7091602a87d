"""``Trajectory.show``: a viewer that plays one trajectory."""

from __future__ import annotations

from typing import Any

from ..model._arm import Arm
from ..motion._trajectory import Trajectory
from ._viewer import Viewer

__all__ = ["show_trajectory"]


def show_trajectory(
    trajectory: Trajectory,
    arm: Arm,
    scene: Any = None,
    *,
    port: int = 8080,
    loop: bool = True,
    block: bool = True,
) -> Viewer:
    """Serve a viewer that plays ``trajectory``; with ``block``, until Ctrl-C.

    Args:
        trajectory: One move or cycle of ``arm``.
        arm: The arm.
        scene: What :class:`Viewer` takes as its scene.
        port: TCP port (the next free one if taken).
        loop: Whether playback starts again at the end.
        block: Whether to wait (until Ctrl-C) and close the viewer; else
            return it running.

    Returns:
        The viewer (closed when ``block``).
    """
    viewer = Viewer(arm, scene, port=port)
    try:
        viewer.play(trajectory, loop=loop)
        if block:
            print(f"cukekin viewer: {viewer.url} (Ctrl-C to stop)", flush=True)
            viewer.wait()
    except BaseException:
        viewer.close()
        raise
    if block:
        viewer.close()
    return viewer
