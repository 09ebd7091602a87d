"""The 3-D viewer: the arm, its scene and its motions in a browser, live or as one HTML page."""

from ..motion._view_hook import register_viewer
from ._show import show_trajectory
from ._viewer import Viewer

register_viewer(show_trajectory)

__all__ = ["Viewer"]
