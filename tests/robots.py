"""Robot files of the example-robot-data package (a test dependency).

Read straight from the installed data package: its Python loader moved to the
separate example-robot-data-loaders, which the tests do not need.
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

import pinocchio as pin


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
