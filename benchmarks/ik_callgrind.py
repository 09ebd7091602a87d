"""One process's numerical IK solve, for counting its instructions with callgrind.

On one thread (``CUKEKIN_NUM_THREADS=1`` is set here): one pose first (which builds the
seed bank), then the ``AnyUrdfIK`` goals (FK images, seed 2) of the robot; it prints the
mean iterations and starts a target. Count only the IK kernel's instructions with::

    valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*Robot::ik*' \
        .venv/bin/python benchmarks/ik_callgrind.py ur5 200
    callgrind_annotate --tree=calling callgrind.out.<pid>

Usage: python benchmarks/ik_callgrind.py [ur5|panda] [targets]
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

os.environ["CUKEKIN_NUM_THREADS"] = "1"
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from benchmarks.bench_any_urdf import _arm, _in_limit_q


def main() -> None:
    """Solve the goals and print their mean iterations, starts and success."""
    robot = sys.argv[1] if len(sys.argv) > 1 else "ur5"
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 200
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
