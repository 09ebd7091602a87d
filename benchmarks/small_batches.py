"""Small batches through the public batch calls: what a batch of 1, 8 or 64 rows costs.

    python benchmarks/small_batches.py      # another build: OTHER/.venv/bin/python this file

Best of 7 repeats of 2000 calls [us per call] of the cucumber arm's ``fk`` and ``jacobian``,
a six-joint D-H arm's ``jacobian`` and the same arm's URDF chain's ``jacobian``, each on a
``(rows, n)`` batch (the batch path; a 1-D ``q`` takes the single-configuration one). Run it
with each build's interpreter in turn: the batch paths that a pass over the large batches
touches must not get slower here. docs/performance.md quotes it.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import cukekin as ck
from benchmarks.bench_kinematics import six_joint_table


def best_us(call: Callable[[], object], repeats: int = 7, calls: int = 2000) -> float:
    """The least mean time of one call over ``repeats`` runs of ``calls`` [us]."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            call()
        best = min(best, (time.perf_counter() - start) / calls)
    return best * 1e6


def main() -> int:
    """Print one line per batch size."""
    arm = ck.CucumberArm()
    six = ck.Arm(six_joint_table())
    urdf = ck.Arm.from_urdf(six.urdf, tool_frame=six.tool_frame)
    rng = np.random.default_rng(0)
    for rows in (1, 8, 64):
        q4 = rng.uniform(arm.dh.lower, arm.dh.upper, (rows, 4))
        q6 = rng.uniform(-1.0, 1.0, (rows, 6))
        cases: dict[str, Callable[[], object]] = {
            "fk": lambda q4=q4: arm.fk(q4),
            "jacobian": lambda q4=q4: arm.jacobian(q4),
            "dh6 jacobian": lambda q6=q6: six.jacobian(q6),
            "urdf jacobian": lambda q6=q6: urdf.jacobian(q6),
        }
        times = "  ".join(f"{name} {best_us(call):.2f}" for name, call in cases.items())
        print(f"{rows:3d} rows [us]: {times}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
