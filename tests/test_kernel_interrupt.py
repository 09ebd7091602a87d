"""Ctrl-C stops the batch kernels (FK, Jacobians, closed-form IK, D-H and URDF chains, cycloids).

Each case runs in a subprocess that sends itself SIGINT while a big batch runs in the
core: the call must raise KeyboardInterrupt soon after Python's handler ran, with rows of
its output still unwritten (the kernel stopped between chunks, not at the end).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

_SCRIPT = """
import os, signal, sys, threading, time
import numpy as np
import cukekin as ck
from tests.robots import robot_arm

rows = {rows}
arm = ck.CucumberArm()
rng = np.random.default_rng(0)
case = {case!r}
if case == "ik":
    target = np.tile([0.7, 0.2, 0.67], (rows, 1))
    out = np.full((rows, 4), np.nan)
    status = np.empty(rows, np.int8)
    call = lambda: arm._ik._core.solve(target, np.zeros(1), None, out, status, None)
elif case == "ik_plain":  # Solver.solve_plain: it makes its outputs, so none to look at
    target = np.tile([0.7, 0.2, 0.67], (rows, 1))
    out = np.full((rows, 1), np.nan)
    call = lambda: arm.ik(target)
elif case == "cucumber_jacobian":
    q = rng.uniform(-1, 1, (rows, 4))
    out = np.full((rows, 6, 4), np.nan)
    from cukekin import _core
    kernel = _core.kin.CucumberKernel(*arm._ik.lengths)
    call = lambda: kernel.jacobian(q, out)
elif case == "dh_fk":
    general = ck.Arm(arm.dh)
    from cukekin.model._kinematics import dh_kernel
    kernel = dh_kernel(general.dh)
    q = rng.uniform(-1, 1, (rows, 4))
    out = np.full((rows, 4, 4), np.nan)
    call = lambda: kernel.fk(q, out)
elif case == "cycloid":  # rows moves of 4 joints, 2000 samples each (float64 q, dq, ddq)
    from cukekin import _core
    b, n = rows, 2000
    t = np.linspace(0.0, 1.0, n)
    ones, zeros = np.ones(b), np.zeros((b, 4))
    out = np.full((b, 4, n), np.nan)
    dq, ddq = np.empty_like(out), np.empty_like(out)
    call = lambda: _core.kin.cycloid(t, np.zeros(b), ones, zeros, zeros + 1.0, zeros + 1.0,
                                     zeros + 1.0, zeros + 1.0, out, dq, ddq)
else:  # a URDF arm's chain kernel
    ur5 = robot_arm("ur5")
    q = rng.uniform(-1, 1, (rows, 6))
    out = np.full((rows, 4, 4), np.nan)
    call = lambda: ur5._core.fk(ur5._tool_id, q, out)
handled = []
def on_sigint(number, frame):
    handled.append(time.monotonic())  # run by the kernel's poll
    raise KeyboardInterrupt
signal.signal(signal.SIGINT, on_sigint)
start = time.monotonic()
# Up to five signals: one that lands in a batch's last chunk is honoured at the batch's
# end with every row done (right, but it proves nothing about the chunks), so the next
# one is sent; the kernel must stop between chunks for one of them.
for attempt in range(5):
    handled.clear()
    threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT)).start()
    try:
        # Batches until the signal lands: on a loaded machine the timer's thread may first
        # run after a whole batch, and a signal polled only at a batch's end proves nothing.
        while time.monotonic() - start < 60.0:
            out.fill(np.nan)
            call()
    except KeyboardInterrupt:
        left = int(np.isnan(out.reshape(rows, -1)[:, 0]).sum())
        if left == 0 and attempt < 4 and handled:
            continue
        print(f"interrupted {{time.monotonic() - handled[0]:.3f}} {{left}}", flush=True)
        sys.exit(3)
    break
print(f"finished {{time.monotonic() - start:.3f}}", flush=True)
"""


@pytest.mark.parametrize(
    ("case", "rows"),
    [
        ("ik", 10_000_000),
        ("ik_plain", 10_000_000),
        ("cucumber_jacobian", 4_000_000),
        ("dh_fk", 6_000_000),
        ("ur5", 3_000_000),
        ("cycloid", 20_000),
    ],
)
def test_ctrl_c_stops_a_big_batch_between_chunks(case: str, rows: int) -> None:
    """Issue 24 (S1 brief 6): the FK, Jacobian and closed-form batches never polled."""
    child = subprocess.run(
        [sys.executable, "-c", _SCRIPT.format(rows=rows, case=case)],
        capture_output=True,
        text=True,
        cwd=Path(__file__).parents[1],
        timeout=120,
        check=False,
    )
    assert child.returncode == 3, (child.stdout, child.stderr)
    word, seconds, left = child.stdout.split()
    assert word == "interrupted"
    assert float(seconds) < 0.5  # from the handler to the raise (~0.1 s on a quiet machine)
    assert int(left) > 0  # stopped between chunks, rows not done


_PROMPT = """
import os, signal, threading, time
import numpy as np
import cukekin as ck
from cukekin import _core

# `make pytest` runs the shards as background jobs, which start with SIGINT ignored, and a
# child inherits that: without Python's own handler the signal would never arrive.
signal.signal(signal.SIGINT, signal.default_int_handler)
rows = 16_000_000
kernel = _core.kin.CucumberKernel(*ck.CucumberArm()._ik.lengths)
q = np.zeros((rows, 4))  # untouched pages: no set-up time
out = np.empty((rows, 4, 4))
start = time.monotonic()
kernel.fk(q, out)  # one whole batch: the scale of this machine's speed now
whole = time.monotonic() - start
late = []
for delay in (0.15, 0.3, 0.45):  # the worst of three: a chunk's end comes at any moment
    sent = []
    def fire():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)
    threading.Timer(delay, fire).start()
    try:
        while True:  # batches until the signal: a fast machine ends one before the timer
            kernel.fk(q, out)
    except KeyboardInterrupt:
        late.append(time.monotonic() - sent[0])
print(max(late), whole, flush=True)
"""


def test_a_16m_row_batch_stops_within_a_tenth_of_a_second() -> None:
    """The chunks were a 1/32 share of the rows: 16M FK rows stopped 0.1-0.4 s after SIGINT."""
    child = subprocess.run(
        [sys.executable, "-c", _PROMPT],
        capture_output=True,
        text=True,
        cwd=Path(__file__).parents[1],
        timeout=30,
        check=False,
    )
    assert child.returncode == 0, (child.stdout, child.stderr)
    late, whole = (float(word) for word in child.stdout.split())
    # From the signal to the raise: ~0.02 s (the 10 ms poll, a 2 ms chunk) on a quiet
    # machine. Under load every thread waits its turn, the batch too: then the stop must
    # still come within a fifth of what the whole batch takes at that moment.
    assert late < max(0.1, whole / 5), (late, whole)


_AT_EXIT = """
import threading, time
import numpy as np
import cukekin as ck
from cukekin import _core

rows = 4_000_000
kernel = _core.kin.CucumberKernel(*ck.CucumberArm()._ik.lengths)
q = np.zeros((rows, 4))
out = np.empty((rows, 4, 4))
started = threading.Event()
def run():
    started.set()
    while True:
        kernel.fk(q, out)  # polls for Ctrl-C every ~10 ms, taking the GIL
threading.Thread(target=run, daemon=True).start()
started.wait()
if {busy}:  # the GIL held to the end: the poll is waiting for it when the exit comes
    end = time.monotonic() + 0.3
    while time.monotonic() < end:
        sum(range(1000))
else:
    time.sleep(0.1)
print("exits", flush=True)
"""


def test_a_daemon_threads_batch_at_exit_does_not_abort_the_process() -> None:
    """The poll took the GIL during shutdown: CPython's pthread_exit hit C++ (std::terminate)."""
    for busy in (False, True, True):
        child = subprocess.run(
            [sys.executable, "-c", _AT_EXIT.format(busy=busy)],
            capture_output=True,
            text=True,
            cwd=Path(__file__).parents[1],
            timeout=60,
            check=False,
        )
        assert (child.returncode, child.stdout, child.stderr) == (0, "exits\n", "")


_NUMERIC = """
import os, signal, threading, time
import numpy as np
from tests.robots import robot_arm

signal.signal(signal.SIGINT, signal.default_int_handler)  # see _PROMPT
ur5 = robot_arm("ur5")
rows, slow = 128_000, 4_000
# Rows that end at once (not finite) and, last, rows out of reach but inside the reach
# bound (every restart runs to its end, ~0.25 ms a row; a target beyond the bound would end
# at once): the last chunk is slow, and one thread alone holds it.
targets = np.full((rows, 3), np.nan)
targets[-slow:] = (1.05, 0.0, 0.3)
start = time.monotonic()
ur5.ik(targets)
whole = time.monotonic() - start
late = []
for _ in range(3):  # the worst of three: which thread takes the slow chunk is chance
    sent = []
    def fire():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)
    threading.Timer(whole / 2, fire).start()
    try:
        while True:
            ur5.ik(targets)
    except KeyboardInterrupt:
        late.append(time.monotonic() - sent[0])
print(max(late), whole, flush=True)
"""


def test_ctrl_c_stops_a_threaded_numeric_ik_batch_whose_other_thread_is_busy() -> None:
    """Robot.ik split its rows without its Cancel: the caller, its share done, waited unpolled."""
    child = subprocess.run(
        [sys.executable, "-c", _NUMERIC],
        capture_output=True,
        text=True,
        cwd=Path(__file__).parents[1],
        env={**os.environ, "CUKEKIN_NUM_THREADS": "2"},
        timeout=120,
        check=False,
    )
    assert child.returncode == 0, (child.stdout, child.stderr)
    late, whole = (float(word) for word in child.stdout.split())
    # From the signal to the raise: the 10 ms poll and one row (~0.25 ms) with the fix; the
    # rest of the other thread's slow chunk (about half the batch) without it.
    assert late < max(0.1, whole / 5), (late, whole)
