"""The paper's open-loop error, staged for a camera: the scenario the docs, CLI and tests run.

The real arm is the cucumber arm with every D-H parameter off (2 mm, 0.3 deg),
its PVC joints sagging under gravity (:data:`cukekin.calibration._simulate.DEFAULT_COMPLIANCE`)
and joint controllers that stop within a dead band of 0.4, 0.8, 0.3 and
0.6 deg of their set-points (the paper's 0-1 deg single-joint precision, as
in ``cukekin demo``). The camera looks along the wrist link from 120 mm behind
and 60 mm above the tool point, tilted down 20 deg; the servo's model of
that mount is off by ``hand_eye_error``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_int, as_vector, describe, frozen_copy
from ..calibration import SimulatedArm
from ..cucumber import CucumberArm, approach_column
from ..model import Arm
from ..motion import approach_axis
from ._camera import PinholeCamera
from ._features import ServoMode
from ._mounted import MountedCamera
from ._rotation import exp_so3
from ._servo import VisualServo
from ._simulate import JointPlant, VisionWorld

__all__ = [
    "DEAD_BANDS",
    "VisionScenario",
    "default_camera",
    "default_mount",
    "look_pose",
    "paper_scenario",
]

DEAD_BANDS = tuple(math.radians(v) for v in (0.4, 0.8, 0.3, 0.6))
"""[rad] The simulated joints' dead bands (the demo's ``SERVO_PRECISION``)."""
FRUIT = (0.70, 0.20, 0.67)  # [m], the paper's experiment 1


def default_camera() -> PinholeCamera:
    """A 640 x 480 camera with a 600 px focal length (56 deg across) and mild barrel distortion."""
    return PinholeCamera(600.0, 600.0, 320.0, 240.0, 640, 480, (-0.12, 0.05, 1e-3, -5e-4, 0.0))


def default_mount(
    arm: Arm,
    q: ArrayLike,
    *,
    back: float = 0.12,
    up: float = 0.06,
    tilt: float = math.radians(20.0),
) -> FloatArray:
    """``transform_camera_to_tool`` of a camera behind and above the tool point, looking ahead.

    Args:
        arm: The arm.
        q: A configuration whose tool frame defines "forward" (its approach
            axis) and "up" (the base's z) [rad].
        back: How far behind the tool point along the approach [m].
        up: How far above it [m].
        tilt: How far the optical axis points down from the approach [rad].
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm (e.g. cukekin.CucumberArm())", describe(arm))
    angles = arm.check_q(q)
    if angles.shape != (arm.n,):
        raise ShapeError("q", f"one configuration ({arm.n},)", f"shape {angles.shape}")
    back = as_float(back, "back", minimum=-1.0, maximum=1.0, unit="m")
    up = as_float(up, "up", minimum=-1.0, maximum=1.0, unit="m")
    tilt = as_float(tilt, "tilt", minimum=-math.pi / 2, maximum=math.pi / 2, unit="rad")
    tool = arm.fk(angles)
    forward = tool[:3, approach_column(arm)]
    above = np.array([0.0, 0.0, 1.0])
    above = above - forward * (forward @ above)
    above /= np.linalg.norm(above)
    z = math.cos(tilt) * forward - math.sin(tilt) * above
    y = -(math.sin(tilt) * forward + math.cos(tilt) * above)
    camera_to_base = np.eye(4)
    camera_to_base[:3, :3] = np.column_stack([np.cross(y, z), y, z])
    camera_to_base[:3, 3] = tool[:3, 3] - back * forward + up * above
    out: FloatArray = np.linalg.inv(tool) @ camera_to_base
    return out


def look_pose(arm: Arm, fruit: ArrayLike = FRUIT) -> FloatArray:
    """Where the default camera sees ``fruit`` near the image centre, 0.26 m away [rad], ``(n,)``.

    The tool 120 mm short of the fruit along the approach and 50 mm above it,
    the wrist pitched down 10 deg: the start of :func:`cukekin.harvest_with_vision`
    in the docs and the CLI.

    Args:
        arm: The cucumber arm.
        fruit: The fruit [m], 3 values.
    """
    if not isinstance(arm, CucumberArm):
        raise InvalidArgumentError("arm", "a CucumberArm (its wrist pitch)", describe(arm))
    point = as_vector(fruit, "fruit", 3)
    axis = approach_axis(arm, np.asarray(arm.ik(point, strict=True).q))
    target = point - 0.12 * axis + np.array([0.0, 0.0, 0.05])
    return np.array(arm.ik(target, pitch=math.radians(-10.0), strict=True).q)


def _offset(
    transform: FloatArray, translation: float, rotation: float, rng: np.random.Generator
) -> FloatArray:
    """``transform`` moved by ``translation`` [m], turned by ``rotation`` [rad], randomly."""
    direction = rng.normal(size=(2, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    delta = np.eye(4)
    delta[:3, :3] = exp_so3(rotation * direction[0])
    delta[:3, 3] = translation * direction[1]
    out: FloatArray = transform @ delta
    return out


@dataclass(frozen=True, eq=False)
class VisionScenario:
    """A world, the servo's model of the camera, and the joints' behaviour.

    Attributes:
        world: The truth (real arm, real mount, fruit, noise).
        mounted: The servo's model: the nominal arm and a hand-eye estimate.
        dead_band: The joints' dead bands [rad], ``(n,)``.
        lag: The joints' time constant [s].
        grasp_point: Where the fruit is grasped, in the tool frame [m], ``(3,)``.
    """

    world: VisionWorld
    mounted: MountedCamera
    dead_band: FloatArray
    lag: float = 0.04
    grasp_point: FloatArray = field(default_factory=lambda: frozen_copy(np.zeros(3)))

    def __post_init__(self) -> None:
        if not isinstance(self.world, VisionWorld):
            raise InvalidArgumentError("world", "a VisionWorld", describe(self.world))
        if not isinstance(self.mounted, MountedCamera):
            raise InvalidArgumentError("mounted", "a MountedCamera", describe(self.mounted))
        n = self.mounted.arm.n
        band = as_float_array(self.dead_band, "dead_band", expected=f"{n} angles >= 0 [rad]")
        if band.shape != (n,) or not (band >= 0).all():
            raise InvalidArgumentError("dead_band", f"{n} angles >= 0 [rad]", describe(band))
        object.__setattr__(self, "dead_band", frozen_copy(band))
        object.__setattr__(self, "lag", as_float(self.lag, "lag", nonnegative=True, unit="s"))
        object.__setattr__(self, "grasp_point", as_vector(self.grasp_point, "grasp_point", 3))

    def servo(self, mode: ServoMode = "pbvs", **options: float) -> VisualServo:
        """The servo on the model camera (``options``: gain, damping, tolerance)."""
        return VisualServo(self.mounted, mode, **options)

    def goal(self, servo: VisualServo) -> FloatArray:
        """The goal features, taught: the view of a fruit held at the grasp point."""
        seen = self.world.teach(self.grasp_point)
        return servo.features(seen.pixel, seen.depth)

    def plant(self, q: ArrayLike) -> JointPlant:
        """Joints at rest at ``q`` [rad] with the scenario's dead bands and lag."""
        return JointPlant(q, self.dead_band, self.lag)


def paper_scenario(
    *,
    fruit: ArrayLike = FRUIT,
    hand_eye_error: tuple[float, float] = (3e-3, math.radians(2.0)),
    pixel_std: float = 0.2,
    depth_std: float = 2e-4,
    fruit_velocity: ArrayLike = (0.0, 0.0, 0.0),
    seed: int = 2,
) -> VisionScenario:
    """The cucumber arm with the paper's sources of error, a camera, and a fruit.

    Args:
        fruit: The fruit's true position [m].
        hand_eye_error: How far the servo's hand-eye model is off: ``(metres, radians)``.
        pixel_std: Pixel noise [px].
        depth_std: Depth noise [m].
        fruit_velocity: The fruit's drift [m/s].
        seed: Seed of the arm's errors, the model's offset and the noise.

    Returns:
        A :class:`VisionScenario`.
    """
    seed = as_int(seed, "seed", minimum=0)
    fruit = as_vector(fruit, "fruit", 3, expected="a point [m], 3 values")
    fruit_velocity = as_vector(fruit_velocity, "fruit_velocity", 3)
    pair = as_float_array(hand_eye_error, "hand_eye_error", expected="(metres, radians)")
    if pair.shape != (2,):
        raise ShapeError("hand_eye_error", "(metres, radians)", f"shape {pair.shape}")
    shift = as_float(pair[0], "hand_eye_error", minimum=0.0, maximum=0.1, unit="m")
    turn = as_float(pair[1], "hand_eye_error", minimum=0.0, maximum=0.5, unit="rad")
    arm = CucumberArm()
    mount = default_mount(arm, arm.ik(FRUIT).q)
    real = SimulatedArm.perturbed(arm, seed=seed)
    world = VisionWorld(
        default_camera(),
        arm,
        mount,
        fruit,
        real,
        pixel_std,
        depth_std,
        fruit_velocity,
        seed,
    )
    model = _offset(mount, shift, turn, np.random.default_rng(seed + 1))
    return VisionScenario(
        world, MountedCamera(default_camera(), arm, model), frozen_copy(np.array(DEAD_BANDS))
    )
