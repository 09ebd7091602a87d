"""Vision: projecting points, one servo step, hand-eye calibration; each beside OpenCV or numpy.

* Projection of N points through the distorted pinhole model: ours, OpenCV's
  ``projectPoints`` and a plain numpy transcription of the formula (the same
  arithmetic, written the obvious way).
* One servo step (features, interaction matrix, the arm's camera Jacobian,
  damped least squares, the limits): ours, against the same law with the
  feature Jacobian by finite differences of the projection (what one writes
  without an interaction matrix).
* Hand-eye calibration from 20 poses with PnP-estimated target poses (0.3 px
  noise): time and accuracy of ours (Park-Martin with and without the
  closure refinement) and of OpenCV's ``calibrateHandEye`` (Tsai, Park,
  Daniilidis), errors against the truth, means over seeds.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

import cukekin as ck
from benchmarks._timing import median_seconds
from cukekin.vision import RateLimits, ServoController


def _cv2() -> Any:
    try:
        import cv2
    except ImportError:  # asv skips a benchmark whose setup raises NotImplementedError
        raise NotImplementedError("opencv-python-headless is not installed (bench extra)") from None
    return cv2


def _numpy_projection(camera: ck.PinholeCamera, p: np.ndarray) -> np.ndarray:
    k1, k2, p1, p2, k3 = camera.distortion
    x, y = p[:, 0] / p[:, 2], p[:, 1] / p[:, 2]
    r2 = x**2 + y**2
    radial = 1 + k1 * r2 + k2 * r2**2 + k3 * r2**3
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x**2)
    yd = y * radial + p1 * (r2 + 2 * y**2) + 2 * p2 * x * y
    return np.column_stack([camera.fx * xd + camera.cx, camera.fy * yd + camera.cy])


class Projection:
    """N camera-frame points in view to pixels."""

    params = [1_000, 1_000_000]
    param_names = ["n"]

    def setup(self, n: int) -> None:
        self.cv2 = _cv2()
        self.camera = ck.default_camera()
        rng = np.random.default_rng(0)
        uv = rng.uniform([0, 0], [639, 479], (n, 2))
        self.points = self.camera.back_project(uv, rng.uniform(0.1, 3.0, n))
        self.matrix, self.coeffs = self.camera.matrix, self.camera.coefficients

    def time_ours(self, n: int) -> None:
        self.camera.project(self.points)

    def time_opencv(self, n: int) -> None:
        self.cv2.projectPoints(self.points, np.zeros(3), np.zeros(3), self.matrix, self.coeffs)

    def time_numpy(self, n: int) -> None:
        _numpy_projection(self.camera, self.points)

    def track_speedup_over_opencv(self, n: int) -> float:
        ours = median_seconds(lambda: self.time_ours(n), repeat=5)
        return median_seconds(lambda: self.time_opencv(n), repeat=5) / ours

    track_speedup_over_opencv.unit = "x"  # type: ignore[attr-defined]

    def track_speedup_over_numpy(self, n: int) -> float:
        ours = median_seconds(lambda: self.time_ours(n), repeat=5)
        return median_seconds(lambda: self.time_numpy(n), repeat=5) / ours

    track_speedup_over_numpy.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, n: int) -> None:
        ours = self.camera.project(self.points)
        theirs, _ = self.cv2.projectPoints(
            self.points, np.zeros(3), np.zeros(3), self.matrix, self.coeffs
        )
        if not np.abs(ours - theirs[:, 0]).max() < 1e-6:
            raise AssertionError("our projection differs from OpenCV's")


def _finite_difference_rates(
    servo: ck.VisualServo, q: np.ndarray, fruit: np.ndarray, goal: np.ndarray
) -> np.ndarray:
    """The same law with d(features)/d(u) by central differences of the projection through FK."""
    mounted, basis = servo.mounted, servo.mounted.arm.rate_basis

    def features(angles: np.ndarray) -> np.ndarray:
        local = mounted.to_camera(fruit, angles)
        return servo.features(mounted.camera.project(local), float(local[2]))

    h = 1e-7
    jac = np.column_stack(
        [
            (features(q + h * basis[:, k]) - features(q - h * basis[:, k])) / (2 * h)
            for k in range(basis.shape[1])
        ]
    )
    u = jac.T @ np.linalg.solve(
        jac @ jac.T + servo.damping**2 * np.eye(3), -servo.gain * (features(q) - goal)
    )
    out: np.ndarray = basis @ u
    return out


class ServoStep:
    """One 10 ms step of the cucumber arm's servo: camera reading in, set-point out."""

    params = ["pbvs", "ibvs"]
    param_names = ["mode"]

    def setup(self, mode: str) -> None:
        scenario = ck.paper_scenario()
        arm = scenario.mounted.arm
        self.q = ck.look_pose(arm)
        self.servo = scenario.servo(mode)  # type: ignore[arg-type]
        self.goal = scenario.goal(self.servo)
        self.fruit = scenario.world.fruit
        local = scenario.mounted.to_camera(self.fruit, self.q)
        self.pixel, self.depth = scenario.mounted.camera.project(local), float(local[2])
        self.limits = RateLimits.of(arm, ck.CAN_PERIOD)
        self.seen = scenario.world.observe(self.q)

    def time_rates(self, mode: str) -> None:
        self.servo.rates(self.q, self.pixel, self.depth, self.goal)

    def time_rates_finite_differences(self, mode: str) -> None:
        _finite_difference_rates(self.servo, self.q, self.fruit, self.goal)

    def time_controller_step(self, mode: str) -> None:
        ServoController(self.servo, self.goal, self.limits, self.q).step(self.seen)

    def track_speedup_over_finite_differences(self, mode: str) -> float:
        ours = median_seconds(lambda: self.time_rates(mode), repeat=7)
        return median_seconds(lambda: self.time_rates_finite_differences(mode), repeat=7) / ours

    track_speedup_over_finite_differences.unit = "x"  # type: ignore[attr-defined]

    def track_step_us(self, mode: str) -> float:
        return 1e6 * median_seconds(lambda: self.time_controller_step(mode), repeat=7)

    track_step_us.unit = "us"  # type: ignore[attr-defined]

    def teardown(self, mode: str) -> None:
        ours = self.servo.rates(self.q, self.pixel, self.depth, self.goal)
        theirs = _finite_difference_rates(self.servo, self.q, self.fruit, self.goal)
        if not np.allclose(ours, theirs, rtol=1e-4, atol=1e-8):
            raise AssertionError("the servo's rates differ from the finite-difference law")


SEEDS = range(8)


class HandEye:
    """20 poses, target poses from PnP on 0.3 px noisy corners; means over seeds."""

    params = ["eye-in-hand"]
    param_names = ["setup"]

    def setup(self, setup: str) -> None:
        import sys
        from pathlib import Path

        sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
        from tests.vision_cases import (
            hand_eye_case,
            observed_by_pnp,
            opencv_hand_eye,
            pose_errors,
            with_pose_noise,
        )

        self.cv2 = _cv2()
        self.opencv_hand_eye = opencv_hand_eye
        errors: dict[str, list[tuple[float, float]]] = {}
        for seed in SEEDS:
            case = hand_eye_case(seed, 20)
            rng = np.random.default_rng(100 + seed)
            tools = with_pose_noise(case["tools"], math.radians(0.02), 2e-4, rng)
            targets = observed_by_pnp(ck.default_camera(), case["targets"], 0.3, rng)
            for refine in (False, True):
                x = ck.calibrate_hand_eye(tools, targets, refine_solution=refine).transform
                errors.setdefault(f"ours{'_refined' if refine else ''}", []).append(
                    pose_errors(x, case["x"])
                )
            for name in ("TSAI", "PARK", "DANIILIDIS"):
                x = opencv_hand_eye(tools, targets, getattr(self.cv2, f"CALIB_HAND_EYE_{name}"))
                errors.setdefault(f"cv2_{name.lower()}", []).append(pose_errors(x, case["x"]))
        self.mean = {k: np.mean(v, axis=0) for k, v in errors.items()}
        self.tools, self.targets = tools, targets

    def time_ours_closed_form(self, setup: str) -> None:
        ck.calibrate_hand_eye(self.tools, self.targets, refine_solution=False)

    def time_ours_refined(self, setup: str) -> None:
        ck.calibrate_hand_eye(self.tools, self.targets)

    def time_opencv_tsai(self, setup: str) -> None:
        self.opencv_hand_eye(self.tools, self.targets, self.cv2.CALIB_HAND_EYE_TSAI)

    def _track(self, key: str, which: int) -> float:
        value = self.mean[key][which]
        return float(np.degrees(value) if which == 0 else 1e3 * value)


for _key in ("ours", "ours_refined", "cv2_tsai", "cv2_park", "cv2_daniilidis"):
    for _which, _unit in ((0, "deg"), (1, "mm")):

        def _make(key: str = _key, which: int = _which) -> object:
            def track(self: HandEye, setup: str) -> float:
                return self._track(key, which)

            return track

        _method = _make()
        _method.unit = _unit  # type: ignore[attr-defined]
        setattr(
            HandEye, f"track_{'rotation' if _which == 0 else 'translation'}_error_{_key}", _method
        )


def _hand_eye_teardown(self: HandEye, setup: str) -> None:
    ours = self.mean["ours_refined"]
    best = np.min([v for k, v in self.mean.items() if k.startswith("cv2")], axis=0)
    if not (ours <= best).all():
        raise AssertionError(
            f"the refined hand-eye is less accurate than OpenCV's best: {ours} vs {best}"
        )


HandEye.teardown = _hand_eye_teardown  # type: ignore[attr-defined]
