"""Motion: the 10 ms clock, cycloids, straight lines, via-moves, the harvest cycle, checks."""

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
from ._harvest import CycleLeg, HarvestCycle, Leg, Waypoint, approach_axis, plan_cycle
from ._line import TimeLaw, line_move
from ._retarget import retarget
from ._trajectory import Trajectory
from ._trajectory_io import MAX_NPZ_BYTES
from ._via import via_moves

__all__ = [
    "CAN_PERIOD",
    "CycleLeg",
    "HarvestCycle",
    "KeepOutBox",
    "KeepOutHalfSpace",
    "Leg",
    "LimitCheck",
    "MAX_NPZ_BYTES",
    "PathCheck",
    "TimeLaw",
    "Trajectory",
    "Waypoint",
    "approach_axis",
    "check_limits",
    "check_path",
    "controller_clock",
    "cycloidal",
    "line_move",
    "min_duration",
    "plan_cycle",
    "retarget",
    "sampled_cycloidal",
    "via_moves",
]
