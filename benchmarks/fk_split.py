"""Where the time of a 1e6-row batch FK and Jacobian goes, against the fill of its output.

    python benchmarks/fk_split.py            # the cucumber arm; --rows N, --rounds R
    python benchmarks/fk_split.py --idle 3   # and the fill after 3 s idle (see below)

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
* ``one thread``: the kernel, warm out, with ``CUKEKIN_NUM_THREADS=1``, and the public call
  so (what a call gets when the other core is busy);

and, steadier on a loaded machine than any ratio of medians, the public call over
``kernel, fresh out`` of the same round (the median of the rounds' ratios): what the
Python front adds to the kernel. Beside each wall time, the CPU time of the process over
the call (``time.process_time``: every thread's, the page faults' kernel time included)
over the fill's: on a machine whose cores other work holds, the wall times measure the
scheduler, while the CPU times still compare the work each call does.

``fill, aligned out``: ``fill`` into a fresh 2 MB aligned output (a view into an
``np.empty`` 4 MB longer: one huge-page fault per 2 MB; the public calls' output before the
output pool), to show what of their lead is the alignment.

The output pool (branch ``outpool``, common/output_pool.hpp): the public calls' large outputs
go back to a pool when the caller drops them, and the next call writes into that memory (no
page faults, no zeroing). ``arm.fk`` and ``arm.jacobian`` above are such a steady loop (each
result dropped at once, as a caller does that overwrites its variable). Then, in rounds of
their own, after the pool was emptied:

* ``arm.fk, outputs kept``: the caller KEEPS every output, so that each call gets fresh
  memory (the figure before the pool). The benchmark holds the last four; an older one is
  released between the timed calls with the pool off (``CUKEKIN_OUTPUT_CACHE_MB=0``: it is
  unmapped), so that no call of this case is handed recycled memory and the process does
  not hold ``--rounds`` outputs;

each round timed beside a fill of its own. For both the steady loop and the kept outputs the
paired ratio is printed: the public call over the fill of the same round, the median and
quartiles over the rounds (steadier than a ratio of medians when the load moves).

The fill is numpy's own: ``np.empty`` maps fresh pages (glibc's ``mmap`` for arrays over
32 MB, made huge-page eligible by numpy's ``madvise``), and ``fill`` writes them on one
thread, paying their first-touch faults (the kernel's zeroing of each page) as it goes.
The public call's output is ``np.empty``'s too, but started on a 2 MB boundary, so that it
takes no 4 kB faults at its head and tail (the fill takes about 500); the kernel's threads
take their faults in parallel, each on its own rows, and write a fresh output with ordinary
stores (common/stream.hpp).

Each line also gives the system (kernel) part of that CPU time (``getrusage``): the page
faults' zeroing and the unmapping of the output when it is freed (Linux splits a thread's
time into user and system by the timer ticks that find it in each, so a call's part is
good to a tick or two, about 1 ms: a pass with no system call can show one). Around each shape, the
huge-page counters of ``/proc/vmstat`` (``thp_fault_alloc``: 2 MB faults served,
``thp_fault_fallback``: refused, so 4 kB pages) and the load average are printed: a run
whose fill is slower than others' is then told apart from one that got no huge pages.

``--idle S`` adds ``fill after S s idle``: the fill timed after the process slept S seconds.
On a VM that returns freed memory to its host (Linux's free page reporting, the
``page_reporting`` kernel parameter: a guest's free memory is handed back about 2 s after
it was freed), the first touch of that memory then takes a host fault per page as well as
the guest's zeroing, and the fill costs many times its usual time (docs/performance.md):
what the first large call after a pause pays into fresh memory. ``arm.fk after S s idle``
times the public call so: its output comes from the pool, whose memory is not free (so not
handed back) while it is kept.

docs/performance.md quotes it.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import cukekin as ck
from cukekin import _core

POOL = "CUKEKIN_OUTPUT_CACHE_MB"
"""The output pool's setting (0: off); an older build has no pool and ignores it."""
KEEP = 4
"""How many outputs the ``outputs kept`` case holds at once."""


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


def _pool_off() -> None:
    """Switches the output pool off (its kept blocks are unmapped at the next allocation)."""
    os.environ[POOL] = "0"  # read by the core at each allocation and release


def _pool_back(before: str | None) -> None:
    if before is None:
        os.environ.pop(POOL, None)
    else:
        os.environ[POOL] = before


def _empty_pool() -> None:
    """Unmaps the pool's kept blocks, where this build has a pool."""
    if hasattr(_core.kin, "output"):
        before = os.environ.get(POOL)
        _pool_off()
        try:
            _core.kin.output((1,))  # an allocation with the cap at 0 evicts every block
        finally:
            _pool_back(before)


def _quartiles(values: list[float]) -> str:
    ordered = sorted(values)
    n = len(ordered)
    return (
        f"{statistics.median(ordered):.3f} (quartiles {ordered[n // 4]:.3f}"
        f" / {ordered[(3 * n) // 4]:.3f})"
    )


def _kept_outputs(public: Callable[[], np.ndarray], shape: tuple[int, ...], rounds: int) -> str:
    """The public call whose caller keeps every output, paired with a fill a round."""
    _empty_pool()
    kept: list[np.ndarray] = [public()]  # untimed, as the first call of every case
    fill: list[float] = []
    call: list[float] = []
    cpu: list[float] = []
    cpu_fill: list[float] = []
    before = os.environ.get(POOL)
    for _ in range(rounds):
        _pool_off()
        try:
            del kept[: max(0, len(kept) - KEEP + 1)]  # released unmapped: never handed out
        finally:
            _pool_back(before)
        start_cpu = time.process_time()
        start = time.perf_counter()
        np.empty(shape).fill(1.0)
        fill.append(time.perf_counter() - start)
        cpu_fill.append(time.process_time() - start_cpu)
        start_cpu = time.process_time()
        start = time.perf_counter()
        kept.append(public())
        call.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    _pool_off()
    try:
        kept.clear()
    finally:
        _pool_back(before)
    ratio = [a / b for a, b in zip(call, fill, strict=True)]
    cpu_ratio = [a / b for a, b in zip(cpu, cpu_fill, strict=True)]
    return (
        f"{statistics.median(call) * 1e3:8.2f} ms (its fills {statistics.median(fill) * 1e3:.2f}"
        f" ms), paired over the fill {_quartiles(ratio)}, CPU {statistics.median(cpu_ratio):.3f}"
    )


def _aligned(shape: tuple[int, ...]) -> np.ndarray:
    """A fresh 2 MB aligned output: a view into an ``np.empty`` 4 MB longer."""
    size = int(np.prod(shape))
    raw = np.empty(size + (4 << 20) // 8)
    skip = (-raw.ctypes.data % (2 << 20)) // 8
    return raw[skip : skip + size].reshape(shape)


def _vmstat() -> dict[str, int]:
    """The huge-page fault counters of /proc/vmstat (empty where there is none)."""
    try:
        text = Path("/proc/vmstat").read_text()
    except OSError:
        return {}
    pairs = (line.split() for line in text.splitlines())
    return {k: int(v) for k, v in pairs if k in ("thp_fault_alloc", "thp_fault_fallback")}


def _load() -> str:
    """The 1-minute load average, or '?' where the system does not give it."""
    try:
        return f"{os.getloadavg()[0]:.2f}"
    except OSError:
        return "?"


def main() -> int:
    """Print the split of both calls."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--idle", type=float, default=0.0, help="add the fill after S s idle")
    args = parser.parse_args()
    if args.rows < 1 or args.rounds < 1 or not 0.0 <= args.idle <= 600.0:
        parser.error("--rows and --rounds take a positive integer, --idle 0 to 600 seconds")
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
            f"one thread, arm.{name}": _one_thread(lambda public=public: public(q)),
        }
        idle: dict[str, float] = {}  # a case's untimed sleep before each call [s]
        if args.idle > 0:
            idle[f"fill after {args.idle:g} s idle"] = args.idle
            cases[f"fill after {args.idle:g} s idle"] = cases["fill"]
            idle[f"arm.{name} after {args.idle:g} s idle"] = args.idle
            cases[f"arm.{name} after {args.idle:g} s idle"] = cases[f"arm.{name}"]
        seconds: dict[str, list[float]] = {case: [] for case in cases}
        cpu: dict[str, list[float]] = {case: [] for case in cases}
        system: dict[str, list[float]] = {case: [] for case in cases}
        for call in cases.values():
            call()
        counters, load = _vmstat(), _load()
        for _ in range(args.rounds):
            for case, call in cases.items():
                time.sleep(idle.get(case, 0.0))
                start_sys = resource.getrusage(resource.RUSAGE_SELF).ru_stime
                start_cpu = time.process_time()
                start = time.perf_counter()
                call()
                seconds[case].append(time.perf_counter() - start)
                cpu[case].append(time.process_time() - start_cpu)
                system[case].append(resource.getrusage(resource.RUSAGE_SELF).ru_stime - start_sys)
        after = _vmstat()
        floor = statistics.median(seconds["fill"])
        cpu_floor = statistics.median(cpu["fill"])
        print(f"{name} of {args.rows} rows, output {np.prod(shape) * 8 / 1e6:.0f} MB")
        for case, times in seconds.items():
            median = statistics.median(times)
            work = statistics.median(cpu[case])
            print(
                f"  {case:24s} {median * 1e3:8.2f} ms  {median / floor:5.2f}x the fill"
                f"  | CPU {work * 1e3:7.2f} ms {work / cpu_floor:5.2f}x"
                f", sys {statistics.median(system[case]) * 1e3:6.2f} ms"
            )
        moved = ", ".join(f"{k} +{after[k] - v}" for k, v in counters.items())
        print(f"  /proc/vmstat: {moved or 'not readable'}; load average {load} -> {_load()}")
        paired = [
            a / b for a, b in zip(seconds[f"arm.{name}"], seconds["kernel, fresh out"], strict=True)
        ]
        print(
            f"  arm.{name} / kernel, fresh out, paired per round: {statistics.median(paired):.3f}"
        )
        steady = [a / b for a, b in zip(seconds[f"arm.{name}"], seconds["fill"], strict=True)]
        print(f"  arm.{name} / fill, paired per round: {_quartiles(steady)}")
        kept = _kept_outputs(lambda public=public: public(q), shape, args.rounds)
        print(f"  arm.{name}, outputs kept: {kept}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
