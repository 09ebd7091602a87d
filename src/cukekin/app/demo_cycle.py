"""The harvest cycle used by the demo, the docs' figures and ``cukekin plan --cycle``.

Public, for scripts that draw or replay the same cycle (docs/make_figures.py):
:func:`demo_waypoints` (from :data:`HOME`, the default start of ``cukekin plan``),
:func:`demo_scene` (the plant around it) and :func:`row_waypoints` (among the
plants of :func:`cukekin.plant_row`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import CucumberArm, KeepOutBox, KeepOutHalfSpace, Waypoint

__all__ = [
    "APPROACH",
    "DROP",
    "FRUIT",
    "HOME",
    "ROW_HOME",
    "demo_scene",
    "demo_waypoints",
    "row_waypoints",
]

HOME = (0.0, 0.8, -1.2, 0.4)  # [rad], where the cycle starts and ends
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
    fruit = FRUIT
    return [
        Waypoint("home", q=HOME),
        Waypoint("grasp", position=fruit, approach=APPROACH),
        Waypoint("cut", position=fruit, duration=0.5, retreat=APPROACH),
        Waypoint("drop", q=DROP),
        Waypoint("home", q=HOME),
    ]


FRUIT = (0.70, 0.20, 0.67)  # [m], the paper's experiment 1: the demo cycle's target
STEM_BEHIND = 0.07  # [m] from the fruit's centre to its stem, away from the arm
PLANT_SPACING = 0.35  # [m] between stems along the row
STEM_HEIGHT = 1.3  # [m]


def demo_scene() -> dict[str, Any]:
    """The plant around the demo cycle's fruit, as the viewer draws it (base frame, m).

    Three stems of the row (the middle one holds the fruit) 70 mm behind the
    fruit, the row behind them as a keep-out plane, and the crate under the
    drop point. The demo cycle's tool path stays out of all of them
    (tests/test_view_app.py checks it with :func:`cukekin.check_path`).

    Returns:
        ``{"obstacles": [KeepOutBox | KeepOutHalfSpace, ...], "targets": [fruit]}``.
    """
    fruit = np.array(FRUIT)
    out = np.array([fruit[0], fruit[1], 0.0]) / np.hypot(fruit[0], fruit[1])  # radial
    along = np.array([-out[1], out[0], 0.0])  # along the row
    obstacles: list[Any] = []
    for k in (-1, 0, 1):
        foot = fruit + STEM_BEHIND * out + k * PLANT_SPACING * along
        foot[2] = 0.0
        half = np.array([0.012, 0.012, 0.0])
        obstacles.append(KeepOutBox(foot - half, foot + half + [0, 0, STEM_HEIGHT]))
    row = float(out @ fruit) + STEM_BEHIND + 0.08
    obstacles.append(KeepOutHalfSpace(normal=tuple(out), offset=row))
    drop = CucumberArm().fk(np.array(DROP))[:3, 3]
    crate = np.array([0.15, 0.15, 0.0])
    obstacles.append(KeepOutBox(drop - crate - [0, 0, drop[2]], drop + crate - [0, 0, 0.12]))
    return {"obstacles": obstacles, "targets": [FRUIT]}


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
