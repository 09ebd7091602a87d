"""The kinematic model of a serial arm: D-H table, URDF writer, Pinocchio-backed `Arm`."""

from ._arm import Arm
from ._dh import Convention, DHLink, DHTable
from ._dh_json import load_dh_table, save_dh_table
from ._locked import LockedArm
from ._units import MAX_LINK_LENGTH
from ._urdf import to_urdf
from ._urdf_check import MAX_URDF_DEPTH

__all__ = [
    "Arm",
    "Convention",
    "DHLink",
    "DHTable",
    "LockedArm",
    "MAX_LINK_LENGTH",
    "MAX_URDF_DEPTH",
    "load_dh_table",
    "save_dh_table",
    "to_urdf",
]
