"""The simulated world a servo is tested in: a real arm, its real camera, a fruit, the joints.

What the simulation knows and the servo does not: the real arm's geometry
(every D-H parameter off, joints that sag under gravity:
:class:`~cukekin.SimulatedArm`), the real hand-eye transform, the fruit's
true position, and the joints' dead band and lag (the paper's 0-1 deg single
joint precision).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_int, as_transform, as_vector, describe
from ..calibration import SimulatedArm
from ..model import Arm
from ._camera import MIN_DEPTH, PinholeCamera

__all__ = ["JointPlant", "Observation", "VisionWorld"]

PLANT_STEP = 1e-3
"""[s] The joints' simulation step (a simulated controller's 1 ms poll, as in canbus)."""


class Observation(NamedTuple):
    """What the camera reports of the fruit: its pixel [px] ``(2,)`` and depth [m]."""

    pixel: FloatArray
    depth: float


@dataclass(frozen=True, eq=False)
class VisionWorld:
    """A fruit seen by the real camera on the real arm.

    Attributes:
        camera: The real camera's intrinsics.
        arm: The nominal arm (its joint angles are the encoders').
        transform_camera_to_tool: The real hand-eye transform, ``(4, 4)``.
        fruit: The fruit's true position in the base frame [m], ``(3,)``, at t = 0.
        real: The real arm (perturbed geometry, sag), or None for the nominal one.
        pixel_std: Pixel noise [px] >= 0.
        depth_std: Depth noise [m] >= 0.
        fruit_velocity: The fruit's drift [m/s], ``(3,)`` (a plant swaying away).
        seed: Seed of the noise.
    """

    camera: PinholeCamera
    arm: Arm
    transform_camera_to_tool: FloatArray
    fruit: FloatArray
    real: SimulatedArm | None = None
    pixel_std: float = 0.2
    depth_std: float = 2e-4
    fruit_velocity: FloatArray = field(default_factory=lambda: np.zeros(3))
    seed: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.camera, PinholeCamera):
            raise InvalidArgumentError("camera", "a PinholeCamera", describe(self.camera))
        if not isinstance(self.arm, Arm):
            raise InvalidArgumentError("arm", "an Arm", describe(self.arm))
        if self.real is not None and (
            not isinstance(self.real, SimulatedArm) or self.real.table.n != self.arm.n
        ):
            raise InvalidArgumentError(
                "real", f"a SimulatedArm of {self.arm.n} joints or None", describe(self.real)
            )
        values = {
            "transform_camera_to_tool": as_transform(
                self.transform_camera_to_tool, "transform_camera_to_tool"
            ),
            "fruit": as_vector(self.fruit, "fruit", 3, expected="a point [m], 3 values"),
            "fruit_velocity": as_vector(self.fruit_velocity, "fruit_velocity", 3),
            "pixel_std": as_float(self.pixel_std, "pixel_std", nonnegative=True, unit="px"),
            "depth_std": as_float(self.depth_std, "depth_std", nonnegative=True, unit="m"),
            "seed": as_int(self.seed, "seed", minimum=0),
        }
        for key, value in values.items():
            object.__setattr__(self, key, value)
        object.__setattr__(self, "_rng", np.random.default_rng(self.seed))

    def real_tool(self, q: ArrayLike) -> FloatArray:
        """The real ``transform_tool_to_base`` at encoder angles ``q`` [rad], ``(4, 4)``."""
        angles = self.arm.check_q(q)
        if angles.shape != (self.arm.n,):
            raise ShapeError("q", f"one configuration ({self.arm.n},)", f"shape {angles.shape}")
        if self.real is None:
            return self.arm.fk(angles)
        out: FloatArray = self.real.arm.fk(self.real.joint_angles(angles[None])[0])
        return out

    def fruit_at(self, t: float) -> FloatArray:
        """The fruit's position at time ``t`` [s], ``(3,)``."""
        time = as_float(t, "t", minimum=-1e9, maximum=1e9, unit="s")
        out: FloatArray = self.fruit + self.fruit_velocity * time
        return out

    def observe(self, q: ArrayLike, t: float = 0.0) -> Observation | None:
        """The fruit's pixel and depth at encoder angles ``q``, with noise; None if out of view.

        Args:
            q: Encoder angles [rad], ``(n,)``.
            t: Time [s] (the fruit may drift).
        """
        pose = self.real_tool(q) @ self.transform_camera_to_tool
        local = pose[:3, :3].T @ (self.fruit_at(t) - pose[:3, 3])
        if not self.camera.in_view(local):  # behind, outside, or a ghost beyond the lens's fold
            return None
        pixel = self.camera.project(local)
        rng: np.random.Generator = self.__dict__["_rng"]
        pixel = pixel + rng.normal(0.0, self.pixel_std, 2) if self.pixel_std else pixel
        if not self.camera.in_image(pixel):
            return None
        depth = float(local[2] + (rng.normal(0.0, self.depth_std) if self.depth_std else 0.0))
        return Observation(pixel, max(depth, 2.0 * MIN_DEPTH))

    def teach(self, point_tool: ArrayLike) -> Observation:
        """What the camera sees of a fruit held at ``point_tool`` in the tool frame, noise-free.

        The servo's goal is taught this way (a fruit put in the gripper once):
        it is then right whatever the hand-eye model's error.

        Args:
            point_tool: The grasp point in the tool frame [m], 3 values.
        """
        p = as_vector(point_tool, "point_tool", 3)
        x = self.transform_camera_to_tool
        local = x[:3, :3].T @ (p - x[:3, 3])
        return Observation(self.camera.project(local), float(local[2]))

    def tool_error(self, q: ArrayLike, point_tool: ArrayLike, t: float = 0.0) -> float:
        """Distance [m] from the real grasp point (``point_tool`` on the real tool) to the fruit.

        Args:
            q: Encoder angles [rad], ``(n,)``.
            point_tool: The grasp point in the tool frame [m], 3 values.
            t: Time [s].
        """
        point = as_vector(point_tool, "point_tool", 3)
        tool = self.real_tool(q)
        grasp = tool[:3, :3] @ point + tool[:3, 3]
        return float(np.linalg.norm(grasp - self.fruit_at(t)))


class JointPlant:
    """Joints that follow their set-points like :class:`cukekin.canbus.ServoModel` (in process).

    A first-order lag towards the set-point, and no correction of an error
    within the dead band (the joint then stops short of its set-point), stepped
    every :data:`PLANT_STEP`: the same law as a simulated CAN joint controller,
    but deterministic and faster than real time.

    Args:
        q: Start angles [rad], ``(n,)``.
        dead_band: Dead band per joint [rad], a scalar or ``(n,)``, >= 0.
        lag: Time constant [s] >= 0.
    """

    def __init__(
        self, q: ArrayLike, dead_band: ArrayLike | Sequence[float] = 0.0, lag: float = 0.05
    ) -> None:
        self._q = np.array(as_float_array(q, "q"), dtype=np.float64)
        if self._q.ndim != 1 or not self._q.size:
            raise ShapeError("q", "start angles (n,)", f"shape {self._q.shape}")
        band = as_float_array(dead_band, "dead_band")
        if band.shape not in ((), self._q.shape):
            raise ShapeError(
                "dead_band", f"a scalar or shape {self._q.shape} [rad]", f"shape {band.shape}"
            )
        band = np.broadcast_to(band, self._q.shape)
        if not (band >= 0).all():
            raise InvalidArgumentError("dead_band", "angles >= 0 [rad]", describe(dead_band))
        self.dead_band = band.copy()
        self.lag = as_float(lag, "lag", nonnegative=True, unit="s")
        self._setpoint = self._q.copy()

    @property
    def q(self) -> FloatArray:
        """The joints' angles now [rad], ``(n,)`` (a copy)."""
        return self._q.copy()

    @property
    def setpoint(self) -> FloatArray:
        """The last set-point [rad], ``(n,)`` (a copy; the start angles before any)."""
        return self._setpoint.copy()

    def advance(self, setpoint: ArrayLike, duration: float) -> None:
        """Take a new set-point and follow it for ``duration`` [s].

        Args:
            setpoint: Joint set-points [rad], ``(n,)``.
            duration: How long [s] >= 0.
        """
        target = as_float_array(setpoint, "setpoint")
        if target.shape != self._q.shape:
            raise ShapeError("setpoint", f"shape {self._q.shape}", f"shape {target.shape}")
        span = as_float(duration, "duration", minimum=0.0, maximum=3600.0, unit="s")
        steps = max(1, round(span / PLANT_STEP))
        self._setpoint = target.copy()
        gain = 1.0 if self.lag == 0.0 else 1.0 - math.exp(-span / steps / self.lag)
        # ``steps`` steps of e <- e (1 - gain) while |e| > dead band, in closed form: the
        # error shrinks geometrically until the first step that lands it in the band
        error = target - self._q
        size = np.abs(error)
        keep = 1.0 - gain
        with np.errstate(divide="ignore", invalid="ignore"):
            needed = np.where(
                size > self.dead_band,
                np.ceil(np.log(np.maximum(self.dead_band, 1e-300) / size) / np.log(keep))
                if 0.0 < keep < 1.0
                else 1.0,
                0.0,
            )
        taken = np.minimum(np.maximum(needed, 0.0), steps)
        self._q = target - error * keep**taken
