"""Joint motion: the 10 ms controller clock, cycloidal moves, the harvest cycle, checks."""

from ._checks import (
    KeepOutBox,
    KeepOutHalfSpace,
    LimitCheck,
    PathCheck,
    check_limits,
    check_path,
)
from ._clock import CAN_PERIOD, controller_clock
from ._cycloid import cycloidal, min_duration, sampled_cycloidal
from ._harvest import HarvestCycle, Waypoint, plan_cycle
from ._trajectory import Trajectory

__all__ = [
    "CAN_PERIOD",
    "HarvestCycle",
    "KeepOutBox",
    "KeepOutHalfSpace",
    "LimitCheck",
    "PathCheck",
    "Trajectory",
    "Waypoint",
    "check_limits",
    "check_path",
    "controller_clock",
    "cycloidal",
    "min_duration",
    "plan_cycle",
    "sampled_cycloidal",
]
