"""The harvest cycle used by the demo, the docs and ``cukekin plan --cycle``."""

from __future__ import annotations

from .. import Waypoint

__all__ = ["demo_waypoints"]

HOME = (0.0, 0.8, -1.2, 0.4)  # [rad]
DROP = (-1.2, 0.6, -0.9, 0.3)  # [rad], over the crate beside the vehicle


def demo_waypoints() -> list[Waypoint]:
    """Home, pre-grasp, grasp, cut (hold 0.5 s), retreat, drop, home."""
    fruit = (0.70, 0.20, 0.67)  # [m], the paper's experiment 1
    approach = (0.60, 0.20, 0.67)
    return [
        Waypoint("home", q=HOME),
        Waypoint("pre-grasp", position=approach),
        Waypoint("grasp", position=fruit),
        Waypoint("cut", position=fruit, duration=0.5),
        Waypoint("retreat", position=approach),
        Waypoint("drop", q=DROP),
        Waypoint("home", q=HOME),
    ]
