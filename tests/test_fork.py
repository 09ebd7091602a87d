"""Issue 10, item 4: after a big batch in the parent, the same calls work in a child.

The parent runs every kernel over more rows than one thread takes (so threads
were started), then a ``multiprocessing`` child made by fork (Linux's default),
spawn and forkserver runs the same calls; the results must be the same bits,
and every wait here is bounded (a hang fails the test instead of blocking).
"""

from __future__ import annotations

import hashlib
import multiprocessing
import threading

import numpy as np
import pytest

import cukekin as ck
from cukekin import _parallel

ROWS = 70_000  # more than _parallel.THREAD_CHUNK and many times the C++ grain
TIMEOUT = 120.0  # [s] a child that hangs fails the test


def _digest(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for array in arrays:
        h.update(np.ascontiguousarray(array).tobytes())
    return h.hexdigest()


def _threaded_sum(rows: int) -> np.ndarray:
    out = np.zeros(rows)

    def kernel(lo: int, hi: int) -> None:
        out[lo:hi] = np.arange(lo, hi, dtype=np.float64) ** 2

    _parallel.for_each_chunk(rows, kernel)
    return out


def run_every_kernel(rows: int) -> dict[str, str]:
    """The digest of each kernel's output on a fixed batch."""
    rng = np.random.default_rng(0)
    arm = ck.CucumberArm()
    general = ck.Arm(arm.dh)
    q = rng.uniform(-1.5, 1.5, (rows, 4))
    targets = arm.tool_position(rng.uniform(arm.lower, arm.upper, (rows, 4)))
    moves = max(1, rows // 50)
    traj = ck.cycloidal(q[:moves], q[moves : 2 * moves], 1.0, np.linspace(0, 1, 300))
    solution = arm.ik(targets)
    return {
        "cucumber_fk": _digest(arm.fk(q)),
        "cucumber_jacobian": _digest(arm.jacobian(q)),
        "cucumber_position": _digest(arm.tool_position(q)),
        "dh_fk": _digest(general.fk(q)),
        "dh_jacobian": _digest(general.jacobian(q)),
        "cycloid": _digest(traj.q, traj.dq, traj.ddq),
        "ik": _digest(solution.q, np.asarray(solution.status)),
        "for_each_chunk": _digest(_threaded_sum(rows)),
    }


@pytest.fixture(scope="module")
def parent_digests() -> dict[str, str]:
    return run_every_kernel(ROWS)  # the big batch in the parent, threads and all


@pytest.mark.parametrize("method", ["fork", "spawn", "forkserver"])
def test_every_kernel_works_in_a_child(parent_digests: dict[str, str], method: str) -> None:
    context = multiprocessing.get_context(method)
    with context.Pool(1) as pool:
        child = pool.apply_async(run_every_kernel, (ROWS,)).get(timeout=TIMEOUT)
    assert child == parent_digests


def test_for_each_chunk_runs_every_row_once_on_several_threads() -> None:
    rows = 3 * _parallel.THREAD_CHUNK + 17
    out = np.zeros(rows)
    names: set[str] = set()

    def kernel(lo: int, hi: int) -> None:
        names.add(threading.current_thread().name)
        out[lo:hi] += 1.0

    _parallel.for_each_chunk(rows, kernel)
    np.testing.assert_array_equal(out, 1.0)
    assert len(names) == min(_parallel.workers(), 8)
    assert threading.active_count() == 1 or all(
        not t.name.startswith("cukekin") for t in threading.enumerate()
    )  # joined: nothing left behind for a fork to inherit


def test_for_each_chunk_reraises_a_failing_span() -> None:
    def kernel(lo: int, hi: int) -> None:
        if lo > 0:
            raise ck.InvalidArgumentError("rows", "a good span", repr(lo))

    if _parallel.workers() == 1:
        pytest.skip("one core: no threads to fail")
    with pytest.raises(ck.InvalidArgumentError, match=r"^rows"):
        _parallel.for_each_chunk(4 * _parallel.THREAD_CHUNK, kernel)
