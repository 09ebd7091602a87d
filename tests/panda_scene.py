"""The Panda scene of issue 33: example-robot-data's Panda before a table, a shelf and plants.

The stock Panda (its URDF's meshes, its SRDF's disabled pairs, the second finger a
mimic of the first, no extra gripper) on a table, with a 7-box shelf in front of it,
6 vertical stems and 6 fruit. The tests and the benchmarks share it.
"""

from __future__ import annotations

from functools import cache

import numpy as np

import cukekin as ck
from tests.robots import PANDA_URDF, robot_arm, robot_file

__all__ = ["panda_checker", "panda_scene", "shared_panda_checker", "shared_row_checker"]


def panda_scene() -> ck.Scene:
    """A table (its top 1 cm below the base), a 7-box shelf, 6 stems and 6 fruit [m]."""
    scene = ck.Scene()
    scene.add_box((0.2, 0.0, -0.035), (1.4, 1.2, 0.05), name="table")
    # The shelf, 0.6 m ahead: two sides, a back, a bottom, a top and two boards.
    x, width, depth, height = 0.75, 0.8, 0.3, 0.9
    for k, y in enumerate((-0.5 * width, 0.5 * width)):
        scene.add_box((x, y, 0.5 * height), (depth, 0.02, height), name=f"shelf_side{k}")
    scene.add_box((x + 0.5 * depth, 0.0, 0.5 * height), (0.02, width, height), name="shelf_back")
    for k, z in enumerate((0.01, 0.3, 0.6, height)):
        scene.add_box((x, 0.0, z), (depth, width, 0.02), name=f"shelf_board{k}")
    for k in range(6):  # stems to the robot's left and right, a fruit hanging from each
        side = -1.0 if k % 2 else 1.0
        stem = np.array([0.1 + 0.08 * k, side * (0.45 + 0.03 * k), 0.0])
        scene.add_capsule(stem, stem + np.array([0.0, 0.0, 1.2]), 0.008, name=f"stem{k}")
        fruit = stem + np.array([0.0, -side * 0.04, 0.4 + 0.1 * k])
        scene.add_capsule(fruit, fruit - np.array([0.0, 0.0, 0.12]), 0.02, name=f"fruit{k}")
    return scene


def panda_checker(**options: object) -> ck.CollisionChecker:
    """The Panda among :func:`panda_scene`, its SRDF's pairs disabled."""
    arm = robot_arm("panda")
    urdf = robot_file(PANDA_URDF)
    srdf = robot_file("panda_description/srdf/panda.srdf")
    return ck.CollisionChecker(
        arm,
        panda_scene(),
        package_dirs=[urdf.parents[4]],
        srdf=srdf,
        **options,  # type: ignore[arg-type]
    )


@cache
def shared_panda_checker() -> ck.CollisionChecker:
    """One :func:`panda_checker` for the whole session (checkers are immutable)."""
    return panda_checker()


@cache
def shared_row_checker() -> ck.CollisionChecker:
    """The cucumber arm among a row of 7 plants, 3 fruit each (seed 0), for the session."""
    return ck.CollisionChecker(
        ck.CucumberArm(), ck.plant_row(plants=7, fruit_per_plant=3, seed=0).scene
    )
