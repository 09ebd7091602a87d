"""One process's numerical IK solve, for counting its instructions with callgrind.

On one thread (``CUKEKIN_NUM_THREADS=1`` is set here): one pose first (which builds the
seed bank), then the ``AnyUrdfIK`` goals (FK images, seed 2) of the robot; it prints the
mean iterations and starts a target. Count only the IK kernel's instructions with::

    valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*Robot::ik*' \
        .venv/bin/python benchmarks/ik_callgrind.py ur5 200
    callgrind_annotate --tree=calling callgrind.out.<pid>

With ``--outside``, the targets are instead those of
``AnyUrdfIKHard.track_unreachable_inside_bound_ms_per_target`` (out of reach inside the
reach bound, the first ``targets`` of its 100), solved at the full budget (every start
run to its end), and it prints the mean iterations and starts a target.

Usage: python benchmarks/ik_callgrind.py [ur5|panda] [targets] [--outside]
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

os.environ["CUKEKIN_NUM_THREADS"] = "1"
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from benchmarks.bench_any_urdf import BUDGET, AnyUrdfIKHard, _arm, _in_limit_q


def main() -> None:
    """Solve the goals and print their mean iterations, starts and success."""
    args = [a for a in sys.argv[1:] if a != "--outside"]
    robot = args[0] if args else "ur5"
    count = int(args[1]) if len(args) > 1 else 200
    if "--outside" in sys.argv[1:]:
        hard = AnyUrdfIKHard()
        hard.setup(robot)
        arm, goal = hard.arm, hard.outside[:count]
        arm.ik(arm.fk(_in_limit_q(arm, 1, 2)))  # builds the bank
        solution = arm.ik(goal, max_iterations=BUDGET[0], restarts=BUDGET[1])
    else:
        arm = _arm(robot)
        goal = arm.fk(_in_limit_q(arm, count, 2))
        arm.ik(goal[:1])  # builds the bank
        solution = arm.ik(goal)
    print(
        f"{robot}: {np.mean(solution.iterations):.2f} iterations, "
        f"{np.mean(solution.attempts):.2f} starts a target, {100 * np.mean(solution.ok):.1f} % ok"
    )


if __name__ == "__main__":
    main()
