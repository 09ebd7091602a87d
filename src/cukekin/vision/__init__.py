"""Vision: a camera on the end-effector and the closed loop it makes (the paper's third remedy).

The camera model (:class:`PinholeCamera`, :class:`MountedCamera`), hand-eye
calibration (:func:`calibrate_hand_eye`), the fruit's position with its
uncertainty (:func:`locate_fruit`, :func:`triangulate_fruit`), visual
servoing (:class:`VisualServo`) within the limits (:class:`RateLimits`), the
loop in process (:func:`run_servo`) and over the CAN link
(:func:`run_servo_over_can`), the simulated world it is tested in, and the
harvest approach that uses it (:func:`harvest_with_vision`).
"""

from ._camera import MAX_DEPTH, MIN_DEPTH, PinholeCamera
from ._can_loop import run_servo_over_can
from ._errors import BehindCameraError, DegenerateMotionError, SingularInteractionError
from ._features import ServoMode, camera_jacobian, interaction_matrix
from ._handeye import HandEyeCalibration, HandEyeMethod, HandEyeSetup, calibrate_hand_eye
from ._harvest import VisionHarvest, harvest_with_vision, open_loop_approach
from ._limits import RateLimits
from ._localise import FruitEstimate, locate_fruit, triangulate_fruit
from ._loop import ServoController, ServoRun, ServoStatus, run_servo
from ._mounted import MountedCamera
from ._scenario import VisionScenario, default_camera, default_mount, look_pose, paper_scenario
from ._servo import VisualServo
from ._simulate import JointPlant, Observation, VisionWorld

__all__ = [
    "MAX_DEPTH",
    "MIN_DEPTH",
    "BehindCameraError",
    "DegenerateMotionError",
    "FruitEstimate",
    "HandEyeCalibration",
    "HandEyeMethod",
    "HandEyeSetup",
    "JointPlant",
    "MountedCamera",
    "Observation",
    "PinholeCamera",
    "RateLimits",
    "ServoController",
    "ServoMode",
    "ServoRun",
    "ServoStatus",
    "SingularInteractionError",
    "VisionHarvest",
    "VisionScenario",
    "VisionWorld",
    "VisualServo",
    "calibrate_hand_eye",
    "camera_jacobian",
    "default_camera",
    "default_mount",
    "harvest_with_vision",
    "interaction_matrix",
    "locate_fruit",
    "look_pose",
    "open_loop_approach",
    "paper_scenario",
    "run_servo",
    "run_servo_over_can",
    "triangulate_fruit",
]
