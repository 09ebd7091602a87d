"""Calibration: measured against modelled, and the model fitted to the measurements.

``pose_error`` and ``estimate_joint_offsets`` compare commanded with measured
joint angles (the paper's FaroArm experiment). ``calibrate`` identifies the
D-H errors, the tool point, the instrument's frame and joint compliance from
measured tool positions; ``calibration_poses`` chooses where to measure;
``SimulatedArm`` is a "real" arm to rehearse on.
"""

from ._arm import CalibratedCucumberArm
from ._csv import Measurements, read_measurements, write_measurements
from ._fit import calibrate
from ._gravity import gravity_torque
from ._offsets import OffsetEstimate, PoseError, estimate_joint_offsets, pose_error
from ._poses import calibration_poses, observability_index
from ._result import Calibration, CalibrationParameter
from ._simulate import SimulatedArm

__all__ = [
    "CalibratedCucumberArm",
    "Calibration",
    "CalibrationParameter",
    "Measurements",
    "OffsetEstimate",
    "PoseError",
    "SimulatedArm",
    "calibrate",
    "calibration_poses",
    "estimate_joint_offsets",
    "gravity_torque",
    "observability_index",
    "pose_error",
    "read_measurements",
    "write_measurements",
]
