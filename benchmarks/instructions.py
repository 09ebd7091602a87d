"""Instructions per call of the single IK call's layers, counted by valgrind (cachegrind).

A count does not move with the machine's load, unlike a time on a shared, noisy
machine: each case runs ``N`` calls and zero calls in two interpreters under
``valgrind --tool=cachegrind --cache-sim=no``, and the difference over ``N`` is the
instructions one call executes (the loop's own ~340 included).

    python benchmarks/instructions.py                      # this interpreter's build
    python benchmarks/instructions.py --python OTHER/bin/python  # another build, same cases
    python benchmarks/instructions.py --layers             # the single call's layers

docs/performance.md quotes it (the 14 Dec build against today's). Needs ``valgrind``.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys

_DRIVER = """
import sys
import numpy as np
import pinocchio as pin
import cukekin as ck

arm = ck.CucumberArm()
point = [0.7, 0.2, 0.67]
model, data, frame = arm.model, arm.model.createData(), arm.tool_frame_id
q = np.zeros(model.nq)
case, n = sys.argv[1], int(sys.argv[2])
if case == "loop":
    for _ in range(n):
        pass
elif case == "pinocchio fk + frame":
    fk, place = pin.forwardKinematics, pin.updateFramePlacement
    for _ in range(n):
        fk(model, data, q)
        place(model, data, frame)
elif case == "arm.ik(list)":
    ik = arm.ik
    for _ in range(n):
        ik(point)
elif case == "arm.ik(8 targets)":
    ik, batch = arm.ik, np.array([point] * 8)
    for _ in range(n):
        ik(batch)
elif case == "layer: solve_point":  # the one-target entry: the kernel, the object made in C
    solve = arm.ik_solver.solve_point
    for _ in range(n):
        solve(point, 0.0)
elif case == "layer: solve_point -> None":  # its dispatch: a float32 pitch returns at once
    solve, pitch = arm.ik_solver.solve_point, np.float32(0.0)
    for _ in range(n):
        solve(point, pitch)
elif case == "layer: object.__new__":  # what making the object in Python cost (main's path)
    from cukekin.model._ik_solution import CucumberIKSolution
    new = object.__new__
    for _ in range(n):
        new(CucumberIKSolution)
elif case == "arm.fk(q)":
    fk = arm.fk
    for _ in range(n):
        fk(q)
"""

CASES = ("loop", "pinocchio fk + frame", "arm.ik(list)", "arm.ik(8 targets)", "arm.fk(q)")
LAYERS = (
    "layer: solve_point",
    "layer: solve_point -> None",
    "layer: object.__new__",
)


def _count(python: str, case: str, calls: int) -> int:
    run = subprocess.run(
        [
            "valgrind",
            "--tool=cachegrind",
            "--cache-sim=no",
            "--cachegrind-out-file=/dev/null",
            python,
            "-c",
            _DRIVER,
            case,
            str(calls),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    found = re.search(r"I\s+refs:\s+([\d,]+)", run.stderr)
    if found is None:
        raise RuntimeError(f"no instruction count in valgrind's output:\n{run.stderr[-2000:]}")
    return int(found.group(1).replace(",", ""))


def main() -> int:
    """Print each case's instructions per call, and its ratio to Pinocchio's FK call."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--python", default=sys.executable, help="the interpreter to count")
    parser.add_argument("--calls", type=int, default=20_000)
    parser.add_argument(
        "--layers", action="store_true", help="the single IK call and its layers instead"
    )
    args = parser.parse_args()
    if shutil.which("valgrind") is None:
        print("valgrind is not installed (apt install valgrind)", file=sys.stderr)
        return 2
    per_call = {}
    cases = ("pinocchio fk + frame", "arm.ik(list)", *LAYERS) if args.layers else CASES
    for case in cases:
        total = _count(args.python, case, args.calls) - _count(args.python, case, 0)
        per_call[case] = total / args.calls
    base = per_call["pinocchio fk + frame"]
    print(f"{args.python}: instructions per call ({args.calls} calls, valgrind cachegrind)")
    for case, value in per_call.items():
        print(f"{case:22s} {value:8.0f}  {value / base:5.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
