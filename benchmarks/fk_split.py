"""Where the time of a 1e6-row batch FK and Jacobian goes, against the fill of its output.

    python benchmarks/fk_split.py            # the cucumber arm; --rows N, --rounds R

Times, alternately in each round (median over the rounds, milliseconds):

* ``fill``: ``np.empty(shape).fill(1.0)``, the floor of ``CucumberFK``'s ratios (fresh
  pages: the kernel's page faults and its writes);
* ``refill``: ``out.fill(1.0)`` on an array already written (the writes alone);
* ``kernel, warm out``: the compiled kernel into that array (its arithmetic and stores,
  no page faults);
* ``kernel, fresh out``: ``np.empty`` and the kernel (what the public call costs, less
  its Python front);
* ``arm.fk`` / ``arm.jacobian``: the public call (its kernel proves ``q`` finite in
  its own pass: there is no front pass over ``q`` since branch ``fkfinite``);
* ``front's finite sum``: the one pass over ``q`` by which the Python front proved it
  finite before (``np.add.reduce``, what an older build's ``arm.fk`` adds: run this file
  with that build's interpreter to see it inside its ``arm.fk``);
* ``one thread``: the kernel, warm out, with ``CUKEKIN_NUM_THREADS=1``;

and, steadier on a loaded machine than any ratio of medians, the public call over
``kernel, fresh out`` of the same round (the median of the rounds' ratios): what the
Python front adds to the kernel. Beside each wall time, the CPU time of the process over
the call (``time.process_time``: every thread's, the page faults' kernel time included)
over the fill's: on a machine whose cores other work holds, the wall times measure the
scheduler, while the CPU times still compare the work each call does.

``fill, aligned out``: ``fill`` into the output that the public calls allocate (2 MB aligned:
one huge-page fault per 2 MB, model/_rows.py), to show what of their lead is the allocation.

The fill is numpy's own: ``np.empty`` maps fresh pages (glibc's ``mmap`` for arrays over
32 MB, made huge-page eligible by numpy's ``madvise``), and ``fill`` writes them on one
thread, paying their first-touch faults (the kernel's zeroing of each page) as it goes.
The public call's output is ``np.empty``'s too, but started on a 2 MB boundary, so that it
takes no 4 kB faults at its head and tail (the fill takes about 500); the kernel's threads
take their faults in parallel, each on its own rows, and write a fresh output with ordinary
stores (common/stream.hpp).

docs/performance.md quotes it.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import cukekin as ck
from cukekin import _core


def _one_thread(call: Callable[[], object]) -> Callable[[], object]:
    def run() -> object:
        before = os.environ.get("CUKEKIN_NUM_THREADS")
        os.environ["CUKEKIN_NUM_THREADS"] = "1"  # read by the core at each call
        try:
            return call()
        finally:
            if before is None:
                del os.environ["CUKEKIN_NUM_THREADS"]
            else:
                os.environ["CUKEKIN_NUM_THREADS"] = before

    return run


def _aligned(shape: tuple[int, ...]) -> np.ndarray:
    """The public calls' own output (2 MB aligned), where this build makes one."""
    try:
        from cukekin.model._rows import output_array
    except ImportError:  # an older build: numpy's
        return np.empty(shape)
    return output_array(shape)


def main() -> int:
    """Print the split of both calls."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--rounds", type=int, default=9)
    args = parser.parse_args()
    arm = ck.CucumberArm()
    kernel = _core.kin.CucumberKernel(*arm.lengths)
    q = np.random.default_rng(0).uniform(arm.dh.lower, arm.dh.upper, (args.rows, 4))
    for name, shape, run, public in (
        ("fk", (args.rows, 4, 4), kernel.fk, arm.fk),
        ("jacobian", (args.rows, 6, 4), kernel.jacobian, arm.jacobian),
    ):
        warm = np.empty(shape)
        warm.fill(0.0)

        def fresh(run: Callable[..., object] = run, shape: tuple[int, ...] = shape) -> object:
            out = np.empty(shape)
            run(q, out)
            return out

        cases: dict[str, Callable[[], object]] = {
            "fill": lambda shape=shape: np.empty(shape).fill(1.0),
            "fill, aligned out": lambda shape=shape: _aligned(shape).fill(1.0),
            "refill": lambda warm=warm: warm.fill(1.0),
            "kernel, warm out": lambda run=run, warm=warm: run(q, warm),
            "kernel, fresh out": fresh,
            f"arm.{name}": lambda public=public: public(q),
            "front's finite sum": lambda: np.add.reduce(q, axis=None),
            "one thread, warm out": _one_thread(lambda run=run, warm=warm: run(q, warm)),
        }
        seconds: dict[str, list[float]] = {case: [] for case in cases}
        cpu: dict[str, list[float]] = {case: [] for case in cases}
        for call in cases.values():
            call()
        for _ in range(args.rounds):
            for case, call in cases.items():
                start_cpu = time.process_time()
                start = time.perf_counter()
                call()
                seconds[case].append(time.perf_counter() - start)
                cpu[case].append(time.process_time() - start_cpu)
        floor = statistics.median(seconds["fill"])
        cpu_floor = statistics.median(cpu["fill"])
        print(f"{name} of {args.rows} rows, output {np.prod(shape) * 8 / 1e6:.0f} MB")
        for case, times in seconds.items():
            median = statistics.median(times)
            work = statistics.median(cpu[case])
            print(
                f"  {case:22s} {median * 1e3:8.2f} ms  {median / floor:5.2f}x the fill"
                f"  | CPU {work * 1e3:7.2f} ms {work / cpu_floor:5.2f}x"
            )
        paired = [
            a / b for a, b in zip(seconds[f"arm.{name}"], seconds["kernel, fresh out"], strict=True)
        ]
        print(
            f"  arm.{name} / kernel, fresh out, paired per round: {statistics.median(paired):.3f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
