"""Hand-eye calibration AX = XB: exact data, noisy data against OpenCV, degenerate motions."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import cukekin as ck
from cukekin.vision import DegenerateMotionError, calibrate_hand_eye, default_camera
from tests.vision_cases import (
    hand_eye_case,
    observed_by_pnp,
    opencv_hand_eye,
    pose_errors,
    rigid,
    with_pose_noise,
)

cv2 = pytest.importorskip("cv2")

METHODS = ("tsai-lenz", "park-martin")
SETUPS = ("eye-in-hand", "eye-to-hand")


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("setup", SETUPS)
@pytest.mark.parametrize("refine", [False, True])
def test_exact_data_gives_the_truth(method: Any, setup: Any, refine: bool) -> None:
    case = hand_eye_case(0, 8, setup=setup)
    result = calibrate_hand_eye(
        case["tools"], case["targets"], setup=setup, method=method, refine_solution=refine
    )
    rot, trans = pose_errors(result.transform, case["x"])
    assert rot < 1e-10 and trans < 1e-10
    assert result.rotation_rms < 1e-10 and result.translation_rms < 1e-10
    assert result.pairs == 28 and result.setup == setup and result.method == method
    assert not result.transform.flags.writeable


@pytest.mark.parametrize("axis", [(0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.6, 0.0, 0.8)])
def test_tsai_lenz_with_a_camera_turned_half_round(axis: tuple[float, float, float]) -> None:
    """A camera upside down on the tool (X turned 180 deg): Tsai-Lenz's P' = tan(90 deg) axis.

    The closed form (OpenCV's too) returned a rotation up to 2 off in its entries.
    """
    tools = hand_eye_case(0, 8)["tools"]
    flip = rigid(np.pi * np.array(axis), [0.03, -0.02, 0.05])
    board = rigid(np.array([0.1, 0.2, 0.3]), [0.6, 0.0, 0.0])
    targets = np.linalg.inv(flip) @ np.linalg.inv(tools) @ board  # G X C = the board, fixed
    result = calibrate_hand_eye(tools, targets, method="tsai-lenz", refine_solution=False)
    rot, trans = pose_errors(result.transform, flip)
    assert rot < 1e-9 and trans < 1e-9, (rot, trans)


def _trial_errors(seed: int, pixel: bool) -> dict[str, tuple[float, float]]:
    case = hand_eye_case(seed, 20)
    rng = np.random.default_rng(100 + seed)
    tools = with_pose_noise(case["tools"], np.radians(0.02), 2e-4, rng)  # the arm's own error
    if pixel:
        targets = observed_by_pnp(default_camera(), case["targets"], 0.3, rng)
    else:
        targets = with_pose_noise(case["targets"], np.radians(0.1), 5e-4, rng)
    out = {}
    for method in METHODS:
        for refine in (False, True):
            x = calibrate_hand_eye(tools, targets, method=method, refine_solution=refine).transform  # type: ignore[arg-type]
            out[f"{method}{' refined' if refine else ''}"] = pose_errors(x, case["x"])
    for name in ("TSAI", "PARK", "HORAUD", "ANDREFF", "DANIILIDIS"):
        x = opencv_hand_eye(tools, targets, getattr(cv2, f"CALIB_HAND_EYE_{name}"))
        out[f"cv2 {name}"] = pose_errors(x, case["x"])
    return out


@pytest.mark.parametrize("pixel", [False, True], ids=["pose-noise", "pixel-noise"])
def test_noisy_data_at_least_as_accurate_as_opencv(pixel: bool) -> None:
    trials = [_trial_errors(seed, pixel) for seed in range(12)]
    mean = {k: np.mean([t[k] for t in trials], axis=0) for k in trials[0]}
    for name, (rot, trans) in sorted(mean.items()):
        print(f"{name:24s} rotation {np.degrees(rot):.4f} deg  translation {trans * 1e3:.3f} mm")
    ours = mean["park-martin refined"]
    for mine, theirs in (("tsai-lenz", "TSAI"), ("park-martin", "PARK")):  # the same closed forms
        assert mean[mine][0] <= 1.02 * mean[f"cv2 {theirs}"][0]
    best_rot = min(v[0] for k, v in mean.items() if k.startswith("cv2"))
    best_trans = min(v[1] for k, v in mean.items() if k.startswith("cv2"))
    assert ours[0] <= best_rot  # the refinement beats every OpenCV method, in both
    assert ours[1] <= best_trans
    assert np.degrees(ours[0]) < 0.1 and ours[1] < 2e-3  # and small against the truth


def test_eye_to_hand_agrees_with_opencv() -> None:
    case = hand_eye_case(5, 15, setup="eye-to-hand")
    rng = np.random.default_rng(9)
    targets = with_pose_noise(case["targets"], np.radians(0.05), 3e-4, rng)
    ours = calibrate_hand_eye(case["tools"], targets, setup="eye-to-hand").transform
    theirs = opencv_hand_eye(case["tools"], targets, cv2.CALIB_HAND_EYE_PARK, setup="eye-to-hand")
    assert pose_errors(ours, case["x"])[0] <= 1.1 * pose_errors(theirs, case["x"])[0] + 1e-6
    assert pose_errors(ours, case["x"])[1] < 3e-3


def test_the_cucumber_arm_calibrates_with_its_two_rotation_axes() -> None:
    """The 4-DOF arm turns only about the vertical (waist) and horizontal (pitch) axes: enough."""
    arm = ck.CucumberArm()
    rng = np.random.default_rng(3)
    q = np.column_stack(
        [rng.uniform(-0.5, 0.5, 15), rng.uniform(0.5, 1.0, 15), rng.uniform(-1.0, -0.5, 15)]
    )
    pitch = rng.uniform(-0.4, 0.4, 15)
    q = np.column_stack([q, pitch - q[:, 1] - q[:, 2]])
    tools = arm.fk(q)
    x = rigid(np.array([0.1, -1.4, 0.2]), np.array([-0.1, 0.0, 0.05]))
    board_base = rigid(np.array([0.0, np.pi / 2, 0.0]), np.array([1.4, 0.0, 0.5]))
    targets = np.linalg.inv(tools @ x) @ board_base
    result = calibrate_hand_eye(tools, targets)
    assert pose_errors(result.transform, x)[1] < 1e-9


def test_degenerate_motions_are_refused() -> None:
    case = hand_eye_case(1, 10)
    with pytest.raises(DegenerateMotionError, match="2 poses"):
        calibrate_hand_eye(case["tools"][:2], case["targets"][:2])
    # pure translations
    shifts = rigid(np.zeros((6, 3)), np.random.default_rng(0).normal(size=(6, 3)) * 0.1)
    with pytest.raises(DegenerateMotionError, match="pure translations") as info:
        calibrate_hand_eye(shifts, shifts)
    assert info.value.argument == "transforms_tool_to_base"
    # turns about one axis only (parallel axes)
    angles = np.linspace(0.0, 1.0, 6)
    turns = rigid(
        np.column_stack([0 * angles, 0 * angles, angles]),
        np.column_stack([angles, 0 * angles, 0 * angles]),
    )
    with pytest.raises(DegenerateMotionError, match="same axis"):
        calibrate_hand_eye(turns, turns)
    with pytest.raises(ck.InvalidArgumentError, match="check the pairing"):
        calibrate_hand_eye(case["tools"], case["targets"][::-1])


@pytest.mark.parametrize(
    ("tools", "targets", "kwargs", "argument"),
    [
        (
            np.eye(4)[None].repeat(3, 0),
            np.eye(4)[None].repeat(4, 0),
            {},
            "transforms_target_to_camera",
        ),
        (np.eye(3)[None].repeat(3, 0), np.eye(3)[None].repeat(3, 0), {}, "transforms_tool_to_base"),
        (
            2 * np.eye(4)[None].repeat(3, 0),
            np.eye(4)[None].repeat(3, 0),
            {},
            "transforms_tool_to_base",
        ),
        (np.full((3, 4, 4), np.nan), np.eye(4)[None].repeat(3, 0), {}, "transforms_tool_to_base"),
        (np.eye(4)[None].repeat(3, 0), np.eye(4)[None].repeat(3, 0), {"method": "magic"}, "method"),
        (
            np.eye(4)[None].repeat(3, 0),
            np.eye(4)[None].repeat(3, 0),
            {"setup": "eye-on-hand"},
            "setup",
        ),
    ],
)
def test_bad_input_is_refused(
    tools: np.ndarray, targets: np.ndarray, kwargs: dict[str, str], argument: str
) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=argument):
        calibrate_hand_eye(tools, targets, **kwargs)  # type: ignore[arg-type]
