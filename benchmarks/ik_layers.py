"""The single IK call layer by layer, each against Pinocchio's FK call in the same run.

``python benchmarks/ik_layers.py``: medians of 7 rounds (3 x 20,000 calls each), the
layers alternating with ``forwardKinematics`` + ``updateFramePlacement``; docs/performance.md
quotes it.
"""

from __future__ import annotations

import timeit
from collections.abc import Callable

import numpy as np
import pinocchio as pin

import cukekin as ck


def main() -> None:
    """Print each layer's seconds per call and its ratio to the Pinocchio call."""
    arm = ck.CucumberArm()
    point = [0.7, 0.2, 0.67]
    array = np.array(point)
    batch = np.array([point])
    model, data, frame = arm.model, arm.model.createData(), arm.tool_frame_id
    q = np.zeros(model.nq)

    def fk() -> None:
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacement(model, data, frame)

    cases: dict[str, Callable[[], object]] = {
        "pinocchio fk + frame": fk,
        "solve_point (kernel + object in C)": lambda: arm.ik_solver.solve_point(point, 0.0),
        "arm.ik(list)": lambda: arm.ik(point),
        "arm.ik(array)": lambda: arm.ik(array),
        "arm.ik(batch of 1)": lambda: arm.ik(batch),
    }
    times: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(7):
        for name, call in cases.items():
            times[name].append(min(timeit.repeat(call, number=20_000, repeat=3)) / 20_000)
    base = float(np.median(times["pinocchio fk + frame"]))
    for name, values in times.items():
        median = float(np.median(values))
        print(f"{name:22s} {median * 1e6:7.3f} us  {median / base:5.2f}x")


if __name__ == "__main__":
    main()
