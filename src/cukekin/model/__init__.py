"""The kinematic model of a serial arm: D-H table, URDF writer, Pinocchio-backed `Arm`."""

from ._arm import Arm
from ._dh import Convention, DHLink, DHTable
from ._urdf import to_urdf

__all__ = ["Arm", "Convention", "DHLink", "DHTable", "to_urdf"]
