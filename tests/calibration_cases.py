"""The simulated calibration of the issue: a perturbed, compliant arm measured 30 times."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

import cukekin as ck

NOISE = 0.013e-3  # [m] the paper's FaroArm
COMPLIANCE = (0.0, 1.5e-3, 2.0e-3, 4.0e-3)  # [rad/(N m)] the simulated PVC joints


@dataclass(frozen=True)
class Scenario:
    arm: ck.CucumberArm
    real: ck.SimulatedArm
    q: np.ndarray  # (30, 4) measured configurations
    measured: np.ndarray  # (30, 3) instrument frame, noisy
    q_held: np.ndarray  # (50, 4) held-out configurations
    exact_held: np.ndarray  # (50, 3) their noise-free positions


@functools.cache
def scenario(seed: int = 0, compliant: bool = True, chosen: bool = True) -> Scenario:
    arm = ck.CucumberArm()
    compliance = COMPLIANCE if compliant else None
    real = ck.SimulatedArm.perturbed(arm, compliance=compliance, seed=seed)
    rng = np.random.default_rng(1000 + seed)
    if chosen:
        q = ck.calibration_poses(arm, 30, seed=seed)
    else:
        q = rng.uniform(arm.lower, arm.upper, (30, 4))
    measured = real.measure(q, noise=NOISE, seed=seed)
    q_held = rng.uniform(arm.lower, arm.upper, (50, 4))
    exact_held = real.measure(q_held, noise=0.0)
    return Scenario(arm, real, q, measured, q_held, exact_held)


@functools.cache
def fitted(seed: int = 0, compliant: bool = True, compliance: bool = True) -> ck.Calibration:
    case = scenario(seed, compliant)
    return ck.calibrate(case.arm, case.q, case.measured, compliance=compliance)


def rms(error: np.ndarray) -> float:
    """RMS of the distances of ``(N, 3)`` errors."""
    return float(np.sqrt(np.mean(np.sum(error**2, axis=-1))))
