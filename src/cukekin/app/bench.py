"""``cukekin bench``: a quick look at the throughput figures, baselines in the same run.

The full asv suite is in benchmarks/ (``make bench``); this measures the three
headline numbers in a few seconds.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from .. import CucumberArm, cycloidal

__all__ = ["median_seconds", "quick_report"]


def median_seconds(fn: Callable[[], object], repeat: int = 7, min_time: float = 0.05) -> float:
    """Median wall time of one call of ``fn`` [s], over ``repeat`` timed batches.

    Each batch runs ``fn`` often enough to last ``min_time``, so short calls are
    not lost in the clock's resolution; a first call warms caches and pools.
    """
    fn()
    start = time.perf_counter()
    fn()
    once = max(time.perf_counter() - start, 1e-9)
    number = max(1, int(min_time / once))
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - start) / number)
    return statistics.median(samples)


def quick_report() -> list[tuple[str, float, str]]:
    """(what, value, unit) rows: IK, FK and trajectory throughput with their baselines."""
    arm = CucumberArm()
    rng = np.random.default_rng(0)
    n = 1_000_000
    q = np.column_stack(
        [rng.uniform(-1.5, 1.5, n), rng.uniform(0, 1.5, n), rng.uniform(-1.5, 0, n)]
    )
    q = np.column_stack([q, -(q[:, 1] + q[:, 2])])
    targets = np.ascontiguousarray(arm.tool_position(q))
    ik = median_seconds(lambda: arm.ik(targets), repeat=5) / n
    numeric = median_seconds(lambda: [arm.numeric_ik(p) for p in targets[:10]], repeat=3) / 10
    single = median_seconds(lambda: arm.ik(targets[0]))
    configs = q[:100_000]
    fk = median_seconds(lambda: arm.fk(configs)) / configs.shape[0]
    model, data, frame = arm.model, arm.data(), arm.tool_frame_id

    def loop() -> None:
        for row in configs[:2000]:
            pin.forwardKinematics(model, data, row)
            pin.updateFramePlacement(model, data, frame)

    fk_loop = median_seconds(loop) / 2000
    q0, qf = rng.uniform(-1.5, 1.5, (10_000, 4)), rng.uniform(-1.5, 1.5, (10_000, 4))
    durations, t = rng.uniform(1.0, 2.0, 10_000), np.linspace(0.0, 2.0, 200)
    traj = median_seconds(lambda: cycloidal(q0, qf, durations, t))

    def write_outputs() -> None:
        for _ in range(3):
            np.empty((10_000, 200, 4)).fill(1.0)

    floor = median_seconds(write_outputs)
    return [
        ("analytic IK, batch of 1e6", 1.0 / ik / 1e6, "M targets/s"),
        ("analytic IK, one target", single * 1e6, "us"),
        ("numerical IK (Pinocchio LM), one target", numeric * 1e3, "ms"),
        ("analytic / numerical, per target", numeric / ik, "x faster"),
        ("batch FK, 1e5 configurations", 1.0 / fk / 1e6, "M configurations/s"),
        ("batch FK / Pinocchio loop", fk_loop / fk, "x faster"),
        ("cycloidal 1e4 moves x 200 x 4, q dq ddq", 8e6 / traj / 1e6, "M joint-samples/s"),
        ("cycloidal / writing its outputs", traj / floor, "x the time"),
    ]
