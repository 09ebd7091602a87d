"""Where the viewer behind :meth:`cukekin.Trajectory.show` plugs in.

The viewer lives in the ``view`` layer, above ``motion``: ``cukekin.view``
registers it here at import, so that ``motion`` never imports ``view``
(tests/test_layering.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .._errors import CukekinError

__all__ = ["register_viewer", "viewer"]

_SHOW: list[Callable[..., Any]] = []


def register_viewer(show: Callable[..., Any]) -> None:
    """Install the function behind :meth:`Trajectory.show`.

    Args:
        show: ``show(trajectory, arm, scene, **options) -> Viewer``.
    """
    _SHOW[:] = [show]


def viewer() -> Callable[..., Any]:
    """The installed function.

    Raises:
        CukekinError: none is installed (``cukekin.view`` was not imported).
    """
    if not _SHOW:
        raise CukekinError("the viewer is not loaded: import cukekin")
    return _SHOW[0]
