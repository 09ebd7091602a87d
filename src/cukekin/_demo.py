"""``cukekin demo``: a worked example of the kinematics (the paper's experiment 1)."""

from __future__ import annotations

import argparse
import math

import numpy as np

from ._cucumber import CucumberArm

__all__ = ["run_demo"]


def run_demo(args: argparse.Namespace) -> int:
    """Print the paper's worked example: IK, FK back, analytic vs numerical."""
    arm = CucumberArm()
    target = np.array([0.700, 0.200, 0.670])
    solution = arm.ik(target)
    numeric = arm.numeric_ik(target)
    print("cukekin: the cucumber arm of Zhang et al. (2009)")
    print(f"  link lengths l1..l4 [mm]: {', '.join(f'{v * 1e3:.1f}' for v in arm.lengths)}")
    print(f"  target [mm]:              {', '.join(f'{v * 1e3:.1f}' for v in target)}")
    print(f"  analytic IK [deg]:        {', '.join(f'{math.degrees(v):.2f}' for v in solution.q)}")
    print("  paper [deg]:              15.95, 55.82, -33.48, -22.34")
    print(f"  FK(IK) residual [m]:      {float(solution.residual):.1e}")
    print(f"  numerical IK [deg]:       {', '.join(f'{math.degrees(v):.2f}' for v in numeric.q)}")
    print(f"  analytic - numerical:     {np.abs(solution.q - numeric.q).max():.1e} rad")
    return 0
