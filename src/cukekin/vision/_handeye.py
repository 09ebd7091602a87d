"""Hand-eye calibration, AX = XB: where the camera is on the tool (or in the room).

Eye-in-hand (the camera on the tool, a target fixed in the room): X is
``transform_camera_to_tool``. With ``G_i`` the tool poses (``transform_tool_to_base``)
and ``C_i`` the target's observed poses (``transform_target_to_camera``),
``G_i X C_i`` is the same for every pose, so for each pair ``(i, j)``::

    A = G_j^-1 G_i,   B = C_j C_i^-1,   A X = X B.

Eye-to-hand (the camera fixed, the target on the tool): X is
``transform_camera_to_base``, and the same equations hold with ``G_i^-1`` for ``G_i``.
Every pair ``i < j`` is used.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import (
    as_float,
    as_float_array,
    as_int,
    as_transform,
    check_rotations,
    describe,
)
from ._errors import DegenerateMotionError
from ._handeye_methods import park_martin, refine, residuals, tsai_lenz
from ._rotation import log_so3

__all__ = [
    "MAX_POSES",
    "MAX_TRANSLATION",
    "MIN_ROTATION",
    "HandEyeCalibration",
    "HandEyeMethod",
    "HandEyeSetup",
    "calibrate_hand_eye",
]

HandEyeMethod = Literal["tsai-lenz", "park-martin"]
"""The closed-form AX = XB solvers (:func:`calibrate_hand_eye`'s ``method``)."""
HandEyeSetup = Literal["eye-in-hand", "eye-to-hand"]
"""Where the camera is: on the tool, or fixed in the room (the target then on the tool)."""

MIN_ROTATION = np.radians(2.0)
"""[rad] Smallest rotation between two poses that counts as a turn (below: a translation)."""
MAX_POSES = 1000
"""Most poses accepted (every pair is used: 1000 poses make half a million pairs)."""
MAX_TRANSLATION = 1e4
"""[m] Largest translation a pose may have (beyond it the residuals' squares overflow)."""
MIN_SPREAD = 0.05
"""Smallest ratio of the second to the first principal spread of the turns' axes."""

_METHODS = {"tsai-lenz": tsai_lenz, "park-martin": park_martin}


@dataclass(frozen=True, eq=False)
class HandEyeCalibration:
    """A solved hand-eye transform, with how well it fits its data.

    Attributes:
        transform: X, ``(4, 4)``: ``transform_camera_to_tool`` (eye-in-hand) or
            ``transform_camera_to_base`` (eye-to-hand).
        setup: Which of the two.
        method: The closed-form solver (the start of the refinement, if ``refined``).
        refined: Whether the closed form was refined.
        rotation_rms: RMS of the pairs' rotation residuals ``|log(A X (X B)^-1)|`` [rad].
        translation_rms: RMS of the pairs' translation residuals [m].
        pairs: Number of pose pairs used.
    """

    transform: FloatArray
    setup: HandEyeSetup
    method: HandEyeMethod
    refined: bool
    rotation_rms: float
    translation_rms: float
    pairs: int

    def __post_init__(self) -> None:
        if not isinstance(self.setup, str) or self.setup not in ("eye-in-hand", "eye-to-hand"):
            raise InvalidArgumentError(
                "setup", "'eye-in-hand' or 'eye-to-hand'", describe(self.setup)
            )
        if not isinstance(self.method, str) or self.method not in _METHODS:
            raise InvalidArgumentError(
                "method", "one of " + ", ".join(map(repr, _METHODS)), describe(self.method)
            )
        if not isinstance(self.refined, (bool, np.bool_)):
            raise InvalidArgumentError("refined", "True or False", describe(self.refined))
        values = {
            "transform": as_transform(self.transform, "transform"),
            "refined": bool(self.refined),
            "rotation_rms": as_float(self.rotation_rms, "rotation_rms", nonnegative=True),
            "translation_rms": as_float(self.translation_rms, "translation_rms", nonnegative=True),
            "pairs": as_int(self.pairs, "pairs", minimum=0),
        }
        for key, value in values.items():
            object.__setattr__(self, key, value)


def _poses(value: ArrayLike, name: str) -> FloatArray:
    poses = as_float_array(value, name, expected="rigid transforms of shape (N, 4, 4)")
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise ShapeError(name, "rigid transforms of shape (N, 4, 4)", f"shape {poses.shape}")
    if len(poses) > MAX_POSES:
        raise ShapeError(name, f"at most MAX_POSES = {MAX_POSES} poses", f"{len(poses)}")
    check_rotations(poses, name)
    far = np.abs(poses[:, :3, 3]).max(axis=-1) > MAX_TRANSLATION
    if far.any():
        k = int(np.argmax(far))
        raise InvalidArgumentError(
            name,
            f"translations within +-{MAX_TRANSLATION:g} m (poses in metres)",
            f"{poses[k, :3, 3].tolist()} at index {k}",
        )
    return poses


def _inverse(t: FloatArray) -> FloatArray:
    out = np.zeros_like(t)
    rt = np.swapaxes(t[..., :3, :3], -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, t[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def _check_motions(a: FloatArray, b: FloatArray) -> None:
    """Refuse pure translations and rotations about parallel axes (X's rotation is then free)."""
    w = log_so3(a[:, :3, :3])
    angle = np.linalg.norm(w, axis=-1)
    turns = angle >= MIN_ROTATION
    if not turns.any():
        raise DegenerateMotionError(
            "transforms_tool_to_base",
            f"no two poses differ by a rotation of {np.degrees(MIN_ROTATION):g} deg or more "
            f"(largest {np.degrees(angle.max()):.3g} deg): pure translations fix no rotation",
        )
    axes = w[turns] / angle[turns, None]
    spread = np.linalg.svd(axes.T @ axes / len(axes), compute_uv=False)
    if spread[1] < MIN_SPREAD * spread[0]:
        raise DegenerateMotionError(
            "transforms_tool_to_base",
            "every turn between poses is about the same axis (spread ratio "
            f"{spread[1] / spread[0]:.2g} < {MIN_SPREAD}): X's translation along it and its "
            "rotation about it are not determined",
        )
    mismatch = np.abs(angle - np.linalg.norm(log_so3(b[:, :3, :3]), axis=-1))
    if np.median(mismatch) > np.radians(5.0):
        raise InvalidArgumentError(
            "transforms_target_to_camera",
            "target poses whose turns match the tool's (A and B rotate by the same angle); "
            "check the pairing, the setup (eye-in-hand or eye-to-hand) and the direction "
            "of each transform",
            f"turns that differ by {np.degrees(np.median(mismatch)):.3g} deg (median)",
        )


def calibrate_hand_eye(
    transforms_tool_to_base: ArrayLike,
    transforms_target_to_camera: ArrayLike,
    *,
    setup: HandEyeSetup = "eye-in-hand",
    method: HandEyeMethod = "park-martin",
    refine_solution: bool = True,
) -> HandEyeCalibration:
    """Solve AX = XB from tool poses and the calibration target's observed poses.

    Args:
        transforms_tool_to_base: The arm's tool poses (its FK at each
            configuration), shape ``(N, 4, 4)``, N >= 3.
        transforms_target_to_camera: The target's pose seen by the camera at
            each of them (e.g. from a checkerboard), shape ``(N, 4, 4)`` [m].
        setup: ``"eye-in-hand"`` (X = ``transform_camera_to_tool``) or
            ``"eye-to-hand"`` (X = ``transform_camera_to_base``).
        method: ``"park-martin"`` or ``"tsai-lenz"``.
        refine_solution: Refine the closed form by Gauss-Newton on every
            pose's closure ``G_i X C_i = Y`` (X and the target's pose Y
            together, rotation and translation at once): more accurate than
            any closed form on noisy data (see tests/test_vision_handeye.py).

    Returns:
        A :class:`HandEyeCalibration`.

    Raises:
        ShapeError: not two stacks of ``(N, 4, 4)`` transforms of the same N.
        InvalidArgumentError: a transform that is not rigid or translates by
            more than :data:`MAX_TRANSLATION`, an unknown setup
            or method, or motions of the tool and the target that do not match.
        DegenerateMotionError: fewer than 3 poses, pure translations, or
            turns all about parallel axes.
    """
    if not isinstance(setup, str) or setup not in ("eye-in-hand", "eye-to-hand"):
        raise InvalidArgumentError("setup", "'eye-in-hand' or 'eye-to-hand'", describe(setup))
    if not isinstance(method, str) or method not in _METHODS:
        raise InvalidArgumentError(
            "method", "one of " + ", ".join(map(repr, _METHODS)), describe(method)
        )
    if not isinstance(refine_solution, (bool, np.bool_)):
        raise InvalidArgumentError("refine_solution", "True or False", describe(refine_solution))
    tool = _poses(transforms_tool_to_base, "transforms_tool_to_base")
    target = _poses(transforms_target_to_camera, "transforms_target_to_camera")
    if tool.shape != target.shape:
        raise ShapeError(
            "transforms_target_to_camera",
            f"shape {tool.shape}, one per tool pose",
            f"shape {target.shape}",
        )
    if len(tool) < 3:
        raise DegenerateMotionError("transforms_tool_to_base", f"{len(tool)} poses")
    if setup == "eye-to-hand":
        tool = _inverse(tool)
    i, j = np.triu_indices(len(tool), k=1)
    a = _inverse(tool[j]) @ tool[i]
    b = target[j] @ _inverse(target[i])
    _check_motions(a, b)
    x = _METHODS[method](a, b)
    if refine_solution:
        length = float(np.median(np.linalg.norm(target[:, :3, 3], axis=-1))) or 1.0
        x = refine(tool, target, x, length)
    rot, trans = residuals(a, b, x)
    return HandEyeCalibration(
        transform=x,
        setup=setup,
        method=method,
        refined=bool(refine_solution),
        rotation_rms=float(np.sqrt(np.mean(np.sum(rot**2, axis=-1)))),
        translation_rms=float(np.sqrt(np.mean(np.sum(trans**2, axis=-1)))),
        pairs=len(a),
    )
