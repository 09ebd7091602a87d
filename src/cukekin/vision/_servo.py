"""Visual servoing of the tool onto a fruit: the control law, for any arm.

With the feature error ``e = s - s*``, the feature Jacobian
``J = L(P) J_cam(q) B`` (interaction matrix, camera Jacobian, and the arm's
:attr:`~cukekin.Arm.rate_basis`: for the cucumber arm the three rates that keep
its wrist constraint) and a gain ``lambda``, the commanded joint rate is::

    dq = -lambda B J^T (J J^T + mu^2 I)^-1 e            (damped least squares)

so that the error decays as ``exp(-lambda t)`` where the arm follows. The
goal ``s*`` is best *taught* (:meth:`cukekin.vision.VisionWorld.teach`, a fruit held in
the gripper once): the hand-eye model then enters only through ``J``, whose
error slows or bends the convergence but does not move where it ends.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, describe
from ._camera import MAX_DEPTH, MIN_DEPTH
from ._errors import BehindCameraError, SingularInteractionError
from ._features import ServoMode, camera_jacobian, feature, interaction_matrix, point_of_feature
from ._mounted import MountedCamera

__all__ = ["MAX_FEATURE", "SINGULAR_RATIO", "VisualServo", "check_goal"]

MAX_FEATURE = 1e4
"""Largest goal feature accepted (metres for PBVS; ``x, y, log Z`` for IBVS)."""


def check_goal(goal: ArrayLike, mode: ServoMode) -> FloatArray:
    """``goal`` as 3 finite features within :data:`MAX_FEATURE`, ``(3,)``.

    Args:
        goal: The goal features.
        mode: Their kind: a PBVS goal is a point, which must lie in front of the camera.

    Raises:
        ShapeError: not 3 values.
        InvalidArgumentError: a value beyond :data:`MAX_FEATURE` (or not real numbers).
        NonFiniteError: NaN or infinite.
        BehindCameraError: a PBVS goal at a depth not above :data:`~cukekin.vision.MIN_DEPTH`
            (the camera could never see the fruit there); an IBVS goal's log depth
            outside ``(log MIN_DEPTH, log MAX_DEPTH]`` is an InvalidArgumentError.
    """
    target = as_float_array(goal, "goal", last=3)
    if target.shape != (3,):
        raise ShapeError("goal", "3 features", f"shape {target.shape}")
    if not (np.abs(target) <= MAX_FEATURE).all():
        raise InvalidArgumentError("goal", f"features within +-{MAX_FEATURE:g}", describe(goal))
    if mode == "pbvs" and not target[2] > MIN_DEPTH:
        raise BehindCameraError("goal", (), float(target[2]), MIN_DEPTH)
    low, high = np.log(MIN_DEPTH), np.log(MAX_DEPTH)
    if mode == "ibvs" and not low < target[2] <= high:  # exp(log Z) overflowed to NaN errors
        raise InvalidArgumentError(
            "goal",
            f"an IBVS goal (x, y, log Z) with log Z in ({low:.3g}, {high:.3g}] "
            f"(a depth from MIN_DEPTH to MAX_DEPTH)",
            describe(goal),
        )
    return target


SINGULAR_RATIO = 1e-6
"""Smallest ratio of the feature Jacobian's singular values before it counts as singular."""


@dataclass(frozen=True, eq=False)
class VisualServo:
    """A position- or image-based servo of one fruit point, for a camera on an arm.

    Attributes:
        mounted: The camera model on the arm (its hand-eye transform is an
            estimate: the servo is meant to work with one off by millimetres).
        mode: ``"pbvs"`` or ``"ibvs"`` (:data:`~cukekin.vision.ServoMode`).
        gain: lambda, the error's decay rate [1/s] > 0.
        damping: mu of the damped least squares [feature units per rad], 0 to 1e3.
        tolerance: Converged when the estimated position error stays below
            this [m] > 0.
    """

    mounted: MountedCamera
    mode: ServoMode = "pbvs"
    gain: float = 8.0
    damping: float = 1e-3
    tolerance: float = 5e-4

    def __post_init__(self) -> None:
        if not isinstance(self.mounted, MountedCamera):
            raise InvalidArgumentError("mounted", "a MountedCamera", describe(self.mounted))
        if not isinstance(self.mode, str) or self.mode not in ("pbvs", "ibvs"):
            raise InvalidArgumentError("mode", "'pbvs' or 'ibvs'", describe(self.mode))
        object.__setattr__(
            self, "gain", as_float(self.gain, "gain", positive=True, maximum=1e3, unit="1/s")
        )
        object.__setattr__(
            self, "damping", as_float(self.damping, "damping", minimum=0.0, maximum=1e3)
        )
        object.__setattr__(
            self, "tolerance", as_float(self.tolerance, "tolerance", positive=True, unit="m")
        )

    def point(self, pixel: ArrayLike, depth: float) -> FloatArray:
        """The fruit in the camera frame [m], ``(3,)``, from its pixel [px] and depth [m]."""
        uv = as_float_array(pixel, "pixel", last=2)
        if uv.shape != (2,):
            raise ShapeError("pixel", "one pixel (u, v)", f"shape {uv.shape}")
        return self.mounted.camera.back_project(
            uv, as_float(depth, "depth", positive=True, unit="m")
        )

    def features(self, pixel: ArrayLike, depth: float) -> FloatArray:
        """The feature vector ``s`` of an observation, ``(3,)``.

        Args:
            pixel: The fruit's pixel [px], 2 values.
            depth: Its depth along the optical axis [m] > 0.
        """
        return feature(self.mode, self.point(pixel, depth))

    def position_error(self, s: FloatArray, goal: FloatArray) -> float:
        """How far [m] the fruit is from where the goal wants it, in the camera frame."""
        return float(
            np.linalg.norm(point_of_feature(self.mode, s) - point_of_feature(self.mode, goal))
        )

    def rates(self, q: ArrayLike, pixel: ArrayLike, depth: float, goal: ArrayLike) -> FloatArray:
        """The joint rates [rad/s] that drive the feature towards ``goal``, ``(n,)``.

        Args:
            q: Joint angles (the last set-point) [rad], ``(n,)``.
            pixel: The fruit's pixel now [px], 2 values.
            depth: Its depth now [m].
            goal: The goal features ``s*``, ``(3,)`` (:meth:`features` of a taught view).

        Returns:
            Joint rates, ``(n,)``; in the span of the arm's ``rate_basis``.

        Raises:
            SingularInteractionError: the feature Jacobian is singular here.
            BehindCameraError: a PBVS goal behind the camera.
        """
        arm = self.mounted.arm
        angles = arm.check_q(q)
        if angles.shape != (arm.n,):
            raise ShapeError("q", f"one configuration ({arm.n},)", f"shape {angles.shape}")
        target = check_goal(goal, self.mode)
        p = self.point(pixel, depth)
        basis = arm.rate_basis
        jac = interaction_matrix(self.mode, p) @ camera_jacobian(self.mounted, angles) @ basis
        sigma = np.linalg.svd(jac, compute_uv=False)
        if jac.shape[1] < 3 or not sigma[-1] > SINGULAR_RATIO * sigma[0]:
            raise SingularInteractionError(float(sigma[-1]), SINGULAR_RATIO * float(sigma[0]))
        error = feature(self.mode, p) - target
        mu2 = self.damping**2
        u = jac.T @ np.linalg.solve(jac @ jac.T + mu2 * np.eye(3), -self.gain * error)
        out: FloatArray = basis @ u
        return out
