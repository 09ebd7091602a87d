"""SingleIK and TinyBatchIK (bench_ik.py) called directly, and the single-target forms.

    python benchmarks/ik_single_forms.py    # run it with each build's interpreter in turn

Prints microseconds per call: the asv classes' ``track_seconds_per_call`` (median of
repeats), and for one target given as a list (a float pitch, an int pitch), as a float32
array and with ``q_near``, and ``arm.fk(q)``, the best of 5 repeats of 20,000 calls.
docs/performance.md quotes it.
"""

from __future__ import annotations

import sys
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import benchmarks.bench_ik as b
import cukekin as ck


def main() -> int:
    """Print the figures."""
    for targets in ("reachable", "mixed"):
        for given in ("array", "list"):
            single = b.SingleIK()
            single.setup(targets, given)
            seconds = single.track_seconds_per_call(targets, given)
            print(f"SingleIK    {targets:9s} {given:5s} {seconds * 1e6:7.3f} us")
        for batch in (1, 8, 64):
            tiny = b.TinyBatchIK()
            tiny.setup(targets, batch)
            seconds = tiny.track_seconds_per_call(targets, batch)
            print(f"TinyBatchIK {targets:9s} {batch:5d} {seconds * 1e6:7.3f} us")
            tiny.teardown(targets, batch)
    arm = ck.CucumberArm()
    point = [0.7, 0.2, 0.67]
    point32 = np.array(point, np.float32)
    q = np.zeros(4)
    forms = {
        "ik(list)": lambda: arm.ik(point),
        "ik(list, pitch=1)": lambda: arm.ik(point, pitch=1),
        "ik(float32)": lambda: arm.ik(point32),
        "ik(list, q_near)": lambda: arm.ik(point, q_near=q),
        "fk(q)": lambda: arm.fk(q),
    }
    calls = 20_000
    for name, call in forms.items():
        best = min(timeit.repeat(call, number=calls, repeat=5)) / calls
        print(f"{name:22s} {best * 1e6:7.3f} us")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
