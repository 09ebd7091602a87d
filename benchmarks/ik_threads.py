"""What a second thread costs the numerical IK: CPU and wall time a call, one thread or two.

For the UR5 (example-robot-data), the ``AnyUrdfIK`` goals (FK images, seed 2), batches of
8 to 1000 targets; each batch size is called repeatedly and the 25th percentiles of the
call's CPU time (every thread's, ``time.process_time``) and wall time are printed, first
in a process with ``CUKEKIN_NUM_THREADS=1``, then in one with 2, alternately, ``--rounds``
times. The CPU time of two threads less that of one is what the second thread costs: its
start and join, and the IK's code and the seed bank brought into its core's caches.

Usage: python benchmarks/ik_threads.py [--rounds N]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SIZES = (8, 16, 32, 64, 128, 256, 1000)


def _measure() -> None:
    """In this process: print one line of the batch sizes' CPU and wall microseconds."""
    sys.path.insert(0, str(ROOT))
    import numpy as np

    from benchmarks.bench_any_urdf import _arm, _in_limit_q

    arm = _arm("ur5")
    goal = arm.fk(_in_limit_q(arm, max(SIZES), 2))
    arm.ik(goal)  # builds the bank
    cells = []
    for n in SIZES:
        batch = goal[:n]
        cpu, wall = [], []
        for _ in range(max(30, 30_000 // n)):
            c0, w0 = time.process_time(), time.perf_counter()
            arm.ik(batch)
            cpu.append(time.process_time() - c0)
            wall.append(time.perf_counter() - w0)
        cells.append(
            f"{n}: {1e6 * np.percentile(cpu, 25):.0f} / {1e6 * np.percentile(wall, 25):.0f}"
        )
    print(f"threads {os.environ['CUKEKIN_NUM_THREADS']}: " + " | ".join(cells), flush=True)


def main() -> None:
    """Run the measuring processes, one thread and two alternately."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        _measure()
        return
    print("targets: CPU us / wall us a call (25th percentiles)")
    for _ in range(args.rounds):
        for threads in ("1", "2"):
            env = {**os.environ, "CUKEKIN_NUM_THREADS": threads}
            subprocess.run([sys.executable, __file__, "--child"], env=env, check=True)


if __name__ == "__main__":
    main()
