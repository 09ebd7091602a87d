"""Issue 10, item 4: after a big batch in the parent, the same calls work in a child.

The parent runs every kernel over more rows than one thread takes (so threads
were started), then a ``multiprocessing`` child made by fork (Linux's default),
spawn and forkserver runs the same calls; the results must be the same bits,
and every wait here is bounded (a hang fails the test instead of blocking).
"""

from __future__ import annotations

import hashlib
import multiprocessing

import numpy as np
import pytest

import cukekin as ck

ROWS = 70_000  # many times the C++ kernels' grain: threads are started
TIMEOUT = 120.0  # [s] a child that hangs fails the test


def _digest(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for array in arrays:
        h.update(np.ascontiguousarray(array).tobytes())
    return h.hexdigest()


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
