"""The harvest cycle used by the demo, the docs and ``cukekin plan --cycle``."""

from __future__ import annotations

from collections.abc import Sequence

from .. import Waypoint

__all__ = ["APPROACH", "ROW_HOME", "demo_waypoints", "row_waypoints"]

HOME = (0.0, 0.8, -1.2, 0.4)  # [rad]
DROP = (-1.2, 0.6, -0.9, 0.3)  # [rad], over the crate beside the vehicle
APPROACH = 0.10  # [m] straight in to the fruit and straight out, along the wrist link
ROW_HOME = (-1.5, 1.5, -1.5, 1.5)  # [rad], parked along a plant row, the wrist up


def demo_waypoints() -> list[Waypoint]:
    """Home, grasp (a straight 100 mm approach), cut (hold 0.5 s, straight retreat), drop, home.

    The approach and the retreat run along the tool's approach axis
    (:func:`cukekin.approach_axis`: the wrist link's direction, radial and
    horizontal at pitch 0), so the gripper does not sweep through the leaves
    and the stem on its last and first 100 mm.
    """
    fruit = (0.70, 0.20, 0.67)  # [m], the paper's experiment 1
    return [
        Waypoint("home", q=HOME),
        Waypoint("grasp", position=fruit, approach=APPROACH),
        Waypoint("cut", position=fruit, duration=0.5, retreat=APPROACH),
        Waypoint("drop", q=DROP),
        Waypoint("home", q=HOME),
    ]


def row_waypoints(fruit: str, center: Sequence[float]) -> list[Waypoint]:
    """The cycle among the plants: parked, grasp ``fruit`` (touching it only), cut, drop, parked.

    Args:
        fruit: The fruit obstacle's name (the gripper may touch it).
        center: Its centre [m], where the tool grasps it.
    """
    position = tuple(float(v) for v in center)
    return [
        Waypoint("home", q=ROW_HOME),
        Waypoint("grasp", position=position, approach=APPROACH, touches=(fruit,)),
        Waypoint("cut", position=position, duration=0.5, retreat=APPROACH, touches=(fruit,)),
        Waypoint("drop", q=DROP),
        Waypoint("home", q=ROW_HOME),
    ]
