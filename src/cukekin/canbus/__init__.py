"""The CAN link of the paper's control system (needs the ``can`` extra).

Set-point frames every 10 ms to four joint controllers over CAN 2.0A at
1 Mbit/s, with the protocol in a DBC file, a streamer, simulated joint
controllers and the upper monitor's cycle.
"""

from __future__ import annotations

from ._bus import open_bus, vcan_available
from ._errors import DuplicateNode, SetpointLimitError, SetpointStepError
from ._load import bus_load, frame_bits
from ._monitor import START_TOLERANCE, CycleResult, UpperMonitor
from ._protocol import DBC_PATH, JOINTS, Codec, JointStatus
from ._report import StreamReport
from ._sim import DEAD_BAND, ServoModel, SimulatedJoint, start_simulated_joints
from ._stats import BusStats, FrameStats, NodeStats
from ._stop import StopKind, StopReason
from ._streamer import SetpointStreamer
from ._targets import targets_from_csv

__all__ = [
    "DBC_PATH",
    "DEAD_BAND",
    "JOINTS",
    "START_TOLERANCE",
    "BusStats",
    "Codec",
    "CycleResult",
    "DuplicateNode",
    "FrameStats",
    "JointStatus",
    "NodeStats",
    "ServoModel",
    "SetpointLimitError",
    "SetpointStepError",
    "SetpointStreamer",
    "SimulatedJoint",
    "StopKind",
    "StopReason",
    "StreamReport",
    "UpperMonitor",
    "bus_load",
    "frame_bits",
    "open_bus",
    "start_simulated_joints",
    "targets_from_csv",
    "vcan_available",
]
