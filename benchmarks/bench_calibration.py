"""Calibration: chosen poses against random ones for the same n, and the cost of a fit.

Quality, not speed, is the claim here: for the same number of measurements,
poses from ``calibration_poses`` give a larger observability index and a smaller
held-out prediction error than poses drawn uniformly inside the limits. Both
are medians over seeds (the simulated arm, its noise and the random poses
change with the seed); the time of ``calibrate`` itself is beside them.
"""

from __future__ import annotations

import numpy as np

import cukekin as ck

SEEDS = range(5)
NOISE = 0.013e-3  # [m] the paper's FaroArm


def _rms(error: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum(error**2, axis=-1))))


class ChosenAgainstRandomPoses:
    """n measurements of the simulated compliant arm: chosen poses vs uniform random ones."""

    params = [15, 30]
    param_names = ["n"]

    def setup(self, n: int) -> None:
        self.arm = ck.CucumberArm()
        self.rows: list[dict[str, float]] = []
        for seed in SEEDS:
            real = ck.SimulatedArm.perturbed(self.arm, seed=seed)
            rng = np.random.default_rng(100 + seed)
            held = rng.uniform(self.arm.lower, self.arm.upper, (200, 4))
            exact = real.measure(held, noise=0.0)
            row: dict[str, float] = {}
            poses = {
                "chosen": ck.calibration_poses(self.arm, n, seed=seed),
                "random": rng.uniform(self.arm.lower, self.arm.upper, (n, 4)),
            }
            for kind, q in poses.items():
                row[f"{kind}_index"] = ck.observability_index(self.arm, q)
                try:
                    fit = ck.calibrate(
                        self.arm, q, real.measure(q, noise=NOISE, seed=seed), compliance=True
                    )
                    row[f"{kind}_rms"] = _rms(fit.predict(held) - exact)
                except ck.InvalidArgumentError:  # a set too poor to calibrate at all
                    row[f"{kind}_rms"] = float("inf")
            self.rows.append(row)
        self.q = poses["chosen"]
        self.measured = real.measure(self.q, noise=NOISE, seed=0)

    def _median(self, key: str) -> float:
        return float(np.median([row[key] for row in self.rows]))

    def track_index_chosen(self, n: int) -> float:
        return self._median("chosen_index")

    def track_index_random(self, n: int) -> float:
        return self._median("random_index")

    def track_index_ratio(self, n: int) -> float:
        return self._median("chosen_index") / self._median("random_index")

    track_index_ratio.unit = "x"  # type: ignore[attr-defined]

    def track_prediction_um_chosen(self, n: int) -> float:
        return 1e6 * self._median("chosen_rms")

    track_prediction_um_chosen.unit = "um"  # type: ignore[attr-defined]

    def track_prediction_um_random(self, n: int) -> float:
        return 1e6 * self._median("random_rms")

    track_prediction_um_random.unit = "um"  # type: ignore[attr-defined]

    def time_calibrate_compliant(self, n: int) -> None:
        ck.calibrate(self.arm, self.q, self.measured, compliance=True)

    def time_calibration_poses(self, n: int) -> None:
        ck.calibration_poses(self.arm, n)

    def teardown(self, n: int) -> None:
        if not self._median("chosen_index") > self._median("random_index"):
            raise AssertionError("chosen poses are not better observed than random ones")
        if not np.isfinite(self._median("chosen_rms")):
            raise AssertionError("chosen poses could not be calibrated")
