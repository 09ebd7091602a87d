"""set_num_threads / num_threads: the core's thread count from Python."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck


@pytest.fixture(autouse=True)
def _restore(monkeypatch: pytest.MonkeyPatch) -> None:
    # monkeypatch puts CUKEKIN_NUM_THREADS back as it was after each test
    monkeypatch.delenv("CUKEKIN_NUM_THREADS", raising=False)


def test_the_count_is_capped_and_uncapped() -> None:
    cores = len(os.sched_getaffinity(0))
    assert ck.num_threads() == cores
    ck.set_num_threads(1)
    assert ck.num_threads() == 1 and os.environ["CUKEKIN_NUM_THREADS"] == "1"
    ck.set_num_threads(10_000)
    assert ck.num_threads() == cores
    ck.set_num_threads(None)
    assert "CUKEKIN_NUM_THREADS" not in os.environ and ck.num_threads() == cores


@pytest.mark.parametrize("bad", [0, -2, 1.5, True, "2"])
def test_bad_counts_are_refused_naming_the_argument(bad: object) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^count: "):
        ck.set_num_threads(bad)  # type: ignore[arg-type]


def test_the_core_reads_the_count_set_from_python() -> None:
    # One thread: a batch's wall time equals its CPU time (no second core is used).
    script = """
import time, numpy as np, cukekin as ck
ck.set_num_threads(1)
arm = ck.CucumberArm()
checker = ck.CollisionChecker(arm, ck.plant_row().scene)
q = np.random.default_rng(0).uniform(arm.lower, arm.upper, (200_000, 4))
cpu, wall = time.process_time(), time.perf_counter()
checker.free(q)
print(time.process_time() - cpu, time.perf_counter() - wall)
"""
    result = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=Path(__file__).parents[1],
        env={k: v for k, v in os.environ.items() if k != "CUKEKIN_NUM_THREADS"},
    )
    assert result.returncode == 0, result.stderr
    cpu, wall = (float(v) for v in result.stdout.split())
    if len(os.sched_getaffinity(0)) > 1:
        assert cpu < 1.3 * wall + 0.05, (cpu, wall)  # two threads would give about twice


@pytest.mark.parametrize(
    "value", ["1", " 1", "+1", "1x", "\t1", "\u00a01", "\u20001", "\u0661", "1\u0661", "-1", "0x1"]
)
def test_num_threads_reads_the_variable_as_the_core_does(
    value: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    # strtol takes ASCII white space and digits only: a no-break space or an Arabic-Indic
    # digit leaves the core on every core, and num_threads must say so.
    from cukekin._core.ik import worker_count

    if len(os.sched_getaffinity(0)) < 2:
        pytest.skip("one core: a cap of 1 and no cap look alike")
    monkeypatch.setenv("CUKEKIN_NUM_THREADS", value)
    assert ck.num_threads() == worker_count()


@pytest.mark.parametrize("where", ["first", "middle", "last"])
def test_an_exception_in_a_worker_thread_reaches_the_caller(where: str) -> None:
    # parallel_for's threads run kernels that report per row; should a body throw all the
    # same (a library it calls, std::bad_alloc), the exception must reach the caller as a
    # Python exception: leaving a std::thread, it ended the process (std::terminate).
    from cukekin._core.ik import parallel_rows, worker_count

    n = 200_000
    fail_row = {"first": 0, "middle": n // 2, "last": n - 1}[where]
    for _ in range(5):  # the failing chunk lands on another thread in some of the runs
        out = np.full(n, -1.0)
        with pytest.raises(RuntimeError, match=f"row {fail_row} failed"):
            parallel_rows(out, fail_row)
    out = np.full(n, -1.0)
    parallel_rows(out, -1)
    np.testing.assert_array_equal(out, np.arange(n, dtype=np.float64))
    assert worker_count() >= 1
