"""Write docs/data/measurements.csv: a simulated FaroArm session of the cucumber arm.

The "real" arm is ``SimulatedArm.perturbed(CucumberArm(), seed=7)``: every D-H
parameter off by millimetres and tenths of a degree, compliant PVC joints, an
instrument 1.5-2.5 m away; 30 poses from ``calibration_poses``, read with
0.013 mm of noise. ``python docs/make_calibration_example.py`` (or
``make figures``) rewrites it; tests/test_calibration_io.py checks it is current.
"""

from __future__ import annotations

from pathlib import Path

import cukekin as ck

OUT = Path(__file__).resolve().parent / "data" / "measurements.csv"
SEED = 7


def write_example(path: Path = OUT) -> Path:
    """Simulate the session and write its CSV to ``path``; returns ``path``."""
    arm = ck.CucumberArm()
    real = ck.SimulatedArm.perturbed(arm, seed=SEED)
    q = ck.calibration_poses(arm, 30, seed=SEED)
    positions = real.measure(q, noise=0.013e-3, seed=SEED)
    path.parent.mkdir(parents=True, exist_ok=True)
    ck.write_measurements(
        path,
        q,
        positions,
        arm.joint_names,
        comment=(
            "Simulated FaroArm session of the cucumber arm (docs/make_calibration_example.py):\n"
            "encoder angles [deg], tool positions [mm] in the instrument's frame."
        ),
    )
    return path


if __name__ == "__main__":
    print(write_example())
