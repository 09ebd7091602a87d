"""Robot files of the example-robot-data package (a test dependency).

Read straight from the installed data package: its Python loader moved to the
separate example-robot-data-loaders, which the tests do not need.
"""

from __future__ import annotations

import importlib.metadata
import itertools
from pathlib import Path

import numpy as np
import pinocchio as pin

import cukekin


def robot_file(suffix: str) -> Path:
    """Path of the installed example-robot-data file ending in ``suffix``."""
    dist = importlib.metadata.distribution("example-robot-data")
    for file in dist.files or ():
        if str(file).endswith(suffix):
            return Path(str(file.locate()))
    raise FileNotFoundError(f"example-robot-data {dist.version} has no file ending in {suffix}")


def ur5_model() -> object:
    """The UR5 of example-robot-data as a pinocchio.Model (no meshes needed)."""
    return pin.buildModelFromUrdf(str(robot_file("ur_description/urdf/ur5_robot.urdf")))


UR5_URDF = "ur_description/urdf/ur5_robot.urdf"
PANDA_URDF = "panda_description/urdf/panda.urdf"
ROBOTS = {"ur5": (UR5_URDF, "tool0"), "panda": (PANDA_URDF, "panda_hand")}
"""Name -> (example-robot-data file, tool frame) of the robots the tests and benchmarks use."""


def robot_arm(name: str) -> cukekin.Arm:
    """A cukekin.Arm of one of :data:`ROBOTS` (read from example-robot-data's URDF)."""
    path, frame = ROBOTS[name]
    return cukekin.Arm.from_urdf(robot_file(path), tool_frame=frame)


def dense(waypoints: np.ndarray, step: float = 0.005) -> np.ndarray:
    """The path through ``waypoints`` sampled so that no joint moves more than ``step``."""
    parts = [
        np.linspace(a, b, max(2, int(np.ceil(np.abs(b - a).max() / step)) + 1))
        for a, b in itertools.pairwise(np.asarray(waypoints))
    ]
    return np.concatenate(parts)
