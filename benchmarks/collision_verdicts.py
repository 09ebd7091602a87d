"""What one-configuration ``free(q)`` costs on the Panda scene, by the fused kernel's verdict.

    python benchmarks/collision_verdicts.py                      # this build's rows
    python benchmarks/collision_verdicts.py --save rows.npy      # keep this build's verdicts
    python benchmarks/collision_verdicts.py --rows-of rows.npy   # time another build's rows

4096 random rows (``--count``) of the Panda scene (``CollisionFused``'s), one thread, CPU
time (``time.process_time``), the best of 5 passes per class [us a row]:

* by the kernel's verdict (``fused_verdicts``): proven free, proven colliding, left open;
* the open rows split by the answer (coal's, through the exact path): free or colliding,
  each through ``free(q)`` and through the exact path alone in one batch
  (``PRUNE_UNFUSED``, one thread, the best of 15, no Python per row);
* the open rows each after three rows proven free (``open among free``): the cost of the
  stream less that of the free rows alone, per open row. A thread's kernel sits out 1024
  rows after 64 with over a quarter open, so the open rows alone (above) are mostly
  checked without it; among free ones, as in a planner's or a random batch, it runs;
* with ``--rows-of``, the classes of the build that saved the file, so that two builds
  are timed on the same rows (a build that proves more rows free proves harder ones: its
  own free rows cost more per row without any row costing more), with how this build
  classes them.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.bench_collision import _checker, _configs
from cukekin._core import col
from cukekin._core.col import PRUNE_UNFUSED

NAMES = {col.FUSED_FREE: "free", col.FUSED_HIT: "colliding", col.FUSED_OPEN: "open"}


def _cost(free: object, rows: np.ndarray) -> float:
    """The best of 5 passes of ``free(row)`` over the rows [us a row]."""
    single = [np.ascontiguousarray(r) for r in rows]
    best = np.inf
    for _ in range(5):
        start = time.process_time()
        for r in single:
            free(r)  # type: ignore[operator]
        best = min(best, time.process_time() - start)
    return 1e6 * best / max(1, len(single))


def main() -> None:
    """Print the shares and the costs."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--save", type=Path, help="write this build's verdicts here")
    parser.add_argument("--rows-of", type=Path, help="time the classes of these verdicts")
    parser.add_argument("--count", type=int, default=4096, help="random rows (4096)")
    args = parser.parse_args()
    checker = _checker("panda")
    q = _configs(checker.arm, args.count, 0)
    verdicts = np.empty(len(q), np.uint8)
    checker._core.fused_verdicts(q, checker.margin, True, verdicts)
    if args.save is not None:
        np.save(args.save, verdicts)
    classes = verdicts if args.rows_of is None else np.load(args.rows_of)
    whose = "this build's" if args.rows_of is None else f"{args.rows_of}'s"
    for code, name in NAMES.items():
        rows = classes == code
        here = ", ".join(f"{NAMES[c]} {int((verdicts[rows] == c).sum())}" for c in NAMES)
        print(
            f"{whose} {name} rows: {100 * rows.mean():.1f} % ({here} here), "
            f"{_cost(checker.free, q[rows]):.2f} us"
        )
    open_rows = q[verdicts == col.FUSED_OPEN]
    answer = checker.free(open_rows)
    os.environ["CUKEKIN_NUM_THREADS"] = "1"
    for name, rows in (("free", open_rows[answer]), ("colliding", open_rows[~answer])):
        batch = np.ascontiguousarray(rows)
        best = np.inf
        for _ in range(15):
            start = time.process_time()
            checker._free(batch, checker.margin, PRUNE_UNFUSED)
            best = min(best, time.process_time() - start)
        print(
            f"open rows that are {name}: {100 * len(rows) / len(q):.1f} % of the rows, "
            f"{_cost(checker.free, rows):.2f} us, the exact path alone "
            f"{1e6 * best / max(1, len(rows)):.2f} us"
        )
    free_rows = q[verdicts == col.FUSED_FREE]
    count = min(len(open_rows), len(free_rows) // 3)
    mixed = np.empty((4 * count, q.shape[1]))
    mixed[0::4] = open_rows[:count]
    for k in range(1, 4):
        mixed[k::4] = free_rows[k - 1 : 3 * count : 3]
    stream = _cost(checker.free, mixed) * 4 * count
    alone = _cost(checker.free, free_rows[: 3 * count]) * 3 * count
    print(f"open among free: {(stream - alone) / max(1, count):.2f} us an open row ({count} rows)")
    print(f"every row: {_cost(checker.free, q):.2f} us")


if __name__ == "__main__":
    main()
