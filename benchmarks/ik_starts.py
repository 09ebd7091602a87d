"""Where the numerical IK's starts begin: the seed bank, or the neutral seed and random ones.

For the UR5 and the Panda (example-robot-data), three target sets of 1000 rows: FK
images of random in-limit configurations, the same with 30 % of the joints on a limit,
and the positions of the first set times 10 (out of reach but for the few near the
base: the full budget each). Each set is solved
with the default options and with ``seed_bank=0`` (the neutral first start, random
restarts: the starts before the bank), alternately, on one thread
(``CUKEKIN_NUM_THREADS=1`` is set here), and the table gives the success (pose error
<= 1e-10 inside the limits, checked by Pinocchio), the mean iterations and starts a
target and the CPU microseconds a target (median of 5 calls).

With ``--histogram``, instead: for the ``AnyUrdfIK`` goals (FK images, seed 2) of each
robot, where the iterations go: the targets by their number of starts, with their mean
iterations and share of all iterations, the iterations of the targets solved from their
first start, and how the first starts end (``restarts=0``: the statuses; a
``JOINT_LIMIT`` start rests on a limit).

Usage: python benchmarks/ik_starts.py [--histogram]
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import Any

os.environ["CUKEKIN_NUM_THREADS"] = "1"
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

import cukekin as ck
from benchmarks.bench_any_urdf import _arm, _in_limit_q, _success

TARGETS = 1000


def _sets(arm: ck.Arm, seed: int) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Name -> (targets, goal poses) of the three sets."""
    rng = np.random.default_rng(seed)
    lower, upper = arm.lower, arm.upper
    q = rng.uniform(lower, upper, (TARGETS, len(lower)))
    on_limit = rng.random(q.shape) < 0.3
    at_limits = np.where(on_limit, np.where(rng.random(q.shape) < 0.5, lower, upper), q)
    free = np.asarray(arm.fk(q))
    limits = np.asarray(arm.fk(at_limits))
    far = free[:, :3, 3] * 10.0
    return {
        "FK images": (free, free),
        "30 % on limits": (limits, limits),
        "positions x10 (mostly out of reach)": (far, far),
    }


def histogram() -> None:
    """Print where the iterations of the AnyUrdfIK goals go, per robot."""
    for robot in ("ur5", "panda"):
        arm = _arm(robot)
        goal = arm.fk(_in_limit_q(arm, TARGETS, 2))
        solution = arm.ik(goal)
        iterations = np.asarray(solution.iterations)
        starts = np.asarray(solution.attempts)
        print(
            f"{robot}: {iterations.mean():.2f} iterations, {starts.mean():.3f} starts a target, "
            f"{100 * np.mean(np.asarray(solution.ok)):.1f} % ok"
        )
        print("| starts | targets | mean iterations | share of the iterations |")
        print("|---|---|---|---|")
        for low, high in ((1, 1), (2, 2), (3, 3), (4, 5), (6, 51)):
            rows = (starts >= low) & (starts <= high)
            if rows.any():
                label = str(low) if low == high else f"{low}-{high}"
                print(
                    f"| {label} | {rows.sum()} | {iterations[rows].mean():.2f} | "
                    f"{iterations[rows].sum() / iterations.sum():.2f} |"
                )
        one = np.bincount(iterations[starts == 1], minlength=31)
        print("targets solved from their first start, by iterations:", one.tolist())
        first = np.asarray(arm.ik(goal, restarts=0).status)
        names = {int(s): s.name for s in ck.IKStatus}
        counts = {names[int(v)]: int((first == v).sum()) for v in np.unique(first)}
        print(f"the first start alone (restarts=0): {counts}")


def main() -> None:
    """Print one row per robot, set and start rule."""
    print("| robot, targets | starts | success | iterations | starts a target | CPU us a target |")
    print("|---|---|---|---|---|---|")
    for robot in ("ur5", "panda"):
        arm = _arm(robot)
        for name, (targets, goal) in _sets(arm, 77).items():
            rows: dict[str, list[float]] = {"bank": [], "no bank": []}
            options: dict[str, dict[str, Any]] = {"bank": {}, "no bank": {"seed_bank": 0}}
            solutions = {}
            for label, kw in options.items():
                solutions[label] = arm.ik(targets, **kw)  # warm (the bank is built here)
            for _ in range(5):
                for label, kw in options.items():
                    start = time.process_time()
                    arm.ik(targets, **kw)
                    rows[label].append(time.process_time() - start)
            for label, solution in solutions.items():
                position_only = targets.ndim == 2
                if position_only:
                    success = float(np.mean(np.asarray(solution.ok)))
                else:
                    success = float(_success(arm, np.asarray(solution.q), goal, False).mean())
                print(
                    f"| {robot}, {name} | {label} | {100 * success:.1f} % | "
                    f"{np.mean(solution.iterations):.1f} | {np.mean(solution.attempts):.2f} | "
                    f"{1e6 * np.median(rows[label]) / TARGETS:.1f} |"
                )


if __name__ == "__main__":
    if "--histogram" in sys.argv[1:]:
        histogram()
    else:
        main()
