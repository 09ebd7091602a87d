"""The output pool (common/output_pool.cpp): large batch outputs on recycled memory.

A large output of a batch FK or Jacobian (``STREAM_BYTES`` or more) is a mapping of the
compiled core's pool; when the caller drops the result's last view, the mapping goes back to
the pool and the next call of a fitting size writes into it. These tests hold the pool to
what makes that safe: a block is reused only once nothing refers to it (views, slices,
memoryviews, other threads), concurrent threads never share live memory, the results are the
bits of fresh memory, the bounds and ``CUKEKIN_OUTPUT_CACHE_MB`` hold, and a forked child
and its parent each stay correct.
"""

from __future__ import annotations

import multiprocessing
import pickle
import queue
import subprocess
import sys
import threading
import tracemalloc
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import cast

import numpy as np
import pytest

import cukekin as ck
from cukekin import _core
from cukekin._typing import FloatArray
from cukekin.model._rows import HUGE_PAGE, RowKernel, output_array, over_rows
from tests.robots import robot_arm

ROWS = 100_000  # FK 12.8 MB, Jacobian 19.2 MB: both over STREAM_BYTES (8 MB)
SHAPE = (ROWS, 6, 4)
ENV = "CUKEKIN_OUTPUT_CACHE_MB"
TIMEOUT = 120.0  # [s] a child or a thread that hangs fails the test


def _address(array: FloatArray) -> int:
    return int(array.__array_interface__["data"][0])


def _kept() -> int:
    """The number of blocks the pool keeps now."""
    return int(_core.kin.output_pool()[0])


def _empty_the_pool() -> None:
    """Unmaps every kept block (a take with the cap at 0 evicts down to it)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(ENV, "0")
        _core.kin.output((1,))  # taken and given back with the pool off: nothing kept
    assert _kept() == 0


@pytest.fixture
def pool(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """An empty pool with its default cap, emptied again afterwards."""
    monkeypatch.delenv(ENV, raising=False)
    _empty_the_pool()
    yield
    _empty_the_pool()


def _q(seed: int, rows: int = ROWS) -> FloatArray:
    arm = ck.CucumberArm()
    return np.random.default_rng(seed).uniform(arm.dh.lower, arm.dh.upper, (rows, 4))


def _same_bits(a: FloatArray, b: FloatArray) -> bool:
    return a.shape == b.shape and bool(np.array_equal(a.view(np.uint64), b.view(np.uint64)))


def test_a_dropped_output_is_reused_and_a_kept_one_never_is(pool: None) -> None:
    arm = ck.CucumberArm()
    q = _q(0)
    first = arm.jacobian(q)
    expected = first.copy()
    at = _address(first)
    assert at % HUGE_PAGE == 0
    del first
    assert _kept() == 1
    second = arm.jacobian(q)  # the same mapping again, rewritten
    assert _address(second) == at and _kept() == 0
    assert _same_bits(second, expected)
    kept = [arm.jacobian(_q(seed)) for seed in range(1, 4)]  # second is still held
    spans = [(_address(a), _address(a) + a.nbytes) for a in (second, *kept)]
    for i, (lo, hi) in enumerate(spans):
        for lo2, hi2 in spans[i + 1 :]:
            assert hi <= lo2 or hi2 <= lo  # no two live results overlap
    for _ in range(3):  # dropped at once: they recycle among themselves, never into `kept`
        assert _address(arm.jacobian(_q(9))) not in [lo for lo, _ in spans]
    assert _same_bits(second, expected)
    for seed, a in enumerate(kept, start=1):
        assert _same_bits(a, arm.jacobian(_q(seed)))


def test_the_last_view_returns_the_memory_not_the_first(pool: None) -> None:
    out = output_array(SHAPE)
    owner = out.base
    assert type(owner).__name__ == "PyCapsule"  # the capsule whose deleter gives it back
    view = out[1:]
    # numpy collapses a view's base only through arrays of the same type that own no data
    # and have an ndarray base; the pool's array has a capsule, so the view holds the array.
    assert view.base is out and out.base is owner
    del out, owner
    assert _kept() == 0
    del view
    assert _kept() == 1


def _holders() -> dict[str, Callable[[FloatArray], object]]:
    return {
        "view": lambda a: a.view(),
        "slice": lambda a: a[ROWS // 2 :, 3],
        "strided": lambda a: a[::7],
        "reshape": lambda a: a.reshape(-1),
        "memoryview": lambda a: a.data,  # the array's memoryview
        "asarray": np.asarray,
        "frombuffer": lambda a: np.frombuffer(a.data),
        "transpose": lambda a: a.T,
    }


@pytest.mark.parametrize("how", sorted(_holders()))
def test_anything_that_refers_to_the_memory_keeps_it_out_of_the_pool(pool: None, how: str) -> None:
    out = output_array(SHAPE)
    out.fill(3.0)
    at = _address(out)
    holder = _holders()[how](out)
    del out
    assert _kept() == 0  # still referred to: not given back
    other = output_array(SHAPE)
    assert _address(other) != at
    other.fill(-1.0)  # writes no memory the holder sees
    seen = np.asarray(holder).reshape(-1)
    assert seen.size > 0 and bool(np.all(seen == 3.0))
    del holder, seen
    assert _kept() == 1  # the last reference gone: back in the pool
    again = output_array(SHAPE)
    assert _address(again) == at


def test_a_pickled_copy_is_its_own_memory(pool: None) -> None:
    arm = ck.CucumberArm()
    q = _q(1)
    out = arm.fk(q)
    loaded = pickle.loads(pickle.dumps(out))
    assert not np.shares_memory(loaded, out)
    at = _address(out)
    del out
    assert _kept() == 1  # the copy does not hold the pool's memory
    reused = arm.fk(_q(2))
    assert _address(reused) == at
    assert _same_bits(loaded, arm.fk(q))


def test_an_out_of_band_pickle_shares_and_keeps_the_memory(pool: None) -> None:
    out = output_array(SHAPE)
    out.fill(5.0)
    at = _address(out)
    buffers: list[pickle.PickleBuffer] = []
    data = pickle.dumps(out, protocol=5, buffer_callback=buffers.append)
    loaded = pickle.loads(data, buffers=buffers)  # zero-copy: the same memory
    assert _address(loaded) == at
    del out, buffers
    assert _kept() == 0
    other = output_array(SHAPE)
    other.fill(-1.0)
    assert _address(other) != at and bool(np.all(loaded == 5.0))
    del loaded
    assert _kept() == 1


def test_an_array_held_by_another_thread_stays_its_own(pool: None) -> None:
    arm = ck.CucumberArm()
    q = _q(3)
    expected = arm.jacobian(q).copy()
    handed: queue.Queue[FloatArray] = queue.Queue()
    dropped = threading.Event()
    checked = threading.Event()
    report: list[bool] = []

    def keeper() -> None:
        held = handed.get(timeout=TIMEOUT)
        dropped.wait(TIMEOUT)
        report.append(_same_bits(held, expected))
        del held
        checked.set()

    thread = threading.Thread(target=keeper)
    thread.start()
    out = arm.jacobian(q)
    at = _address(out)
    handed.put(out)
    del out
    for seed in range(4, 7):  # the main thread's calls recycle among themselves
        assert _address(arm.jacobian(_q(seed))) != at
    dropped.set()
    assert checked.wait(TIMEOUT)
    thread.join(TIMEOUT)
    assert report == [True]
    assert _address(arm.jacobian(q)) == at  # the thread's drop gave it back


def test_threads_never_share_live_memory(pool: None) -> None:
    arm = ck.CucumberArm()
    threads = 6
    qs = [_q(100 + t, rows=50_000 + 10_000 * t) for t in range(threads)]  # sizes 8-20 MB
    expected = [arm.fk(q) for q in qs]
    live: dict[int, tuple[int, int]] = {}
    lock = threading.Lock()
    failures: list[str] = []
    start = threading.Barrier(threads)

    def work(tid: int) -> None:
        start.wait(TIMEOUT)
        for i in range(12):
            out = arm.fk(qs[tid]) if i % 2 else output_array((qs[tid].shape[0], 6, 4))
            lo = _address(out)
            with lock:
                for other, (lo2, hi2) in live.items():
                    if lo < hi2 and lo2 < lo + out.nbytes:
                        failures.append(f"thread {tid} got memory thread {other} holds")
                live[tid] = (lo, lo + out.nbytes)
            if i % 2 and not _same_bits(out, expected[tid]):
                failures.append(f"thread {tid}: wrong FK")
            out.fill(float(tid))
            _core.kin.output((1 << 20,))  # another thread's turn at the pool between
            if not bool(np.all(out == float(tid))):
                failures.append(f"thread {tid}: its output was overwritten")
            with lock:
                del live[tid]
            del out

    workers = [threading.Thread(target=work, args=(t,)) for t in range(threads)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join(TIMEOUT)
    assert not any(worker.is_alive() for worker in workers)
    assert failures == []
    entries, kept_bytes, cap = _core.kin.output_pool()
    assert entries <= _core.kin.OUTPUT_POOL_ENTRIES and kept_bytes <= cap


def test_the_cap_bounds_what_is_kept(pool: None, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(ENV, "16")
    assert _core.kin.output_pool()[2] == 16 << 20
    a, b = output_array((ROWS, 4, 4)), output_array((ROWS, 4, 4))  # 12.8 MB: 14 MB blocks
    del a, b
    entries, kept_bytes, _ = _core.kin.output_pool()
    assert entries == 1 and kept_bytes == 14 << 20
    big = output_array(SHAPE)  # 19.2 MB: over the cap, never kept
    del big
    assert _core.kin.output_pool()[:2] == (1, 14 << 20)
    monkeypatch.setenv(ENV, "8")  # lowered: the next call evicts down to it
    small = output_array((ROWS, 3, 4))  # 9.6 MB: the 14 MB block would fit, but is unmapped
    assert _core.kin.output_pool()[:2] == (0, 0)
    del small
    assert _kept() == 0  # its 10 MB block is over the new cap too


def test_the_pool_keeps_a_bounded_number_of_blocks(pool: None) -> None:
    outputs = [output_array((1 << 20,)) for _ in range(_core.kin.OUTPUT_POOL_ENTRIES + 3)]
    del outputs
    assert _kept() == _core.kin.OUTPUT_POOL_ENTRIES


def test_only_a_fitting_block_is_reused(pool: None) -> None:
    big = output_array((6 << 20,))  # 48 MB
    at = _address(big)
    del big
    small = output_array((2 << 20,))  # 16 MB: the 48 MB block is over twice that
    assert _address(small) != at and _kept() == 1
    larger = output_array((7 << 20,))  # 56 MB: the 48 MB block is too short
    assert _address(larger) != at and _kept() == 1
    fits = output_array((4 << 20,))  # 32 MB: within [32, 64] MB
    assert _address(fits) == at and _kept() == 0
    del small, larger, fits


@pytest.mark.parametrize("value", ["abc", "-5", "", "12x"])
def test_a_malformed_setting_means_the_default(
    pool: None, monkeypatch: pytest.MonkeyPatch, value: str
) -> None:
    monkeypatch.delenv(ENV, raising=False)
    default = _core.kin.output_pool()[2]
    assert 0 < default <= 1 << 30
    monkeypatch.setenv(ENV, value)
    assert _core.kin.output_pool()[2] == default


@pytest.mark.parametrize(
    ("value", "megabytes"), [("0 ", 0), ("\t0\n", 0), (" 0", 0), (" 16 ", 16), ("+16\r\n", 16)]
)
def test_blanks_around_the_setting_are_ignored(
    pool: None, monkeypatch: pytest.MonkeyPatch, value: str, megabytes: int
) -> None:
    # "0 " (a trailing blank, as a quoted shell line or a file's newline leaves) meant the
    # default, 1 GiB kept, where " 0" switched the pool off.
    monkeypatch.setenv(ENV, value)
    assert _core.kin.output_pool()[2] == megabytes << 20
    out = output_array((ROWS, 4, 4))  # 12.8 MB: a 14 MB block, under 16 MB
    del out
    assert _kept() == (1 if megabytes else 0)


@pytest.mark.parametrize("value", [" ", "\t\n", "- 1", "1 2", "+"])
def test_blanks_alone_or_inside_mean_the_default(
    pool: None, monkeypatch: pytest.MonkeyPatch, value: str
) -> None:
    monkeypatch.delenv(ENV, raising=False)
    default = _core.kin.output_pool()[2]
    monkeypatch.setenv(ENV, value)
    assert _core.kin.output_pool()[2] == default


def test_tracemalloc_sees_a_pooled_output(pool: None) -> None:
    arm = ck.CucumberArm()
    q = _q(12)
    warm = arm.jacobian(q)  # a recycled block is traced again when it is handed out
    del warm
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        out = arm.jacobian(q)
        held = tracemalloc.get_traced_memory()[0] - before
        del out
        after = tracemalloc.get_traced_memory()[0] - before
    finally:
        tracemalloc.stop()
    # The output's bytes, as numpy traces its own arrays (it read 0: benchmarks/
    # bench_kinematics.py's peak over the output's bytes was 0.0 for every large batch).
    assert SHAPE[0] * 24 * 8 <= held < SHAPE[0] * 24 * 8 + (1 << 20)
    assert after < 1 << 20  # untraced when it goes back
    assert _kept() == 1


def _no_memory(*args: object, **kwargs: object) -> FloatArray:
    raise MemoryError


@pytest.mark.parametrize("error", ["non-finite", "kernel", "copy"])
def test_a_kept_error_keeps_no_output(
    pool: None, monkeypatch: pytest.MonkeyPatch, error: str
) -> None:
    q = _q(13)
    q[ROWS - 1, 1] = np.nan
    if error == "copy":  # the copy of q fails after the output was taken
        monkeypatch.setattr(np, "ascontiguousarray", _no_memory)
    errors: list[BaseException] = []
    for _ in range(3):  # a caller collecting its failures
        try:
            if error == "kernel":  # a compiled call that raises (nanobind: wrong arguments)
                over_rows(cast(RowKernel, _core.kin.output), q, (6, 4))
            else:
                ck.CucumberArm().jacobian(q)
        except (ck.NonFiniteError, ck.InvalidArgumentError, TypeError) as exc:
            errors.append(exc)
    monkeypatch.undo()
    # Each error's traceback holds over_rows' frame: with the output still in it, every
    # kept error held a 19 MB block out of the pool (3 fresh mappings, none kept).
    assert len(errors) == 3
    assert _kept() == 1


def test_zero_makes_every_output_fresh(pool: None, monkeypatch: pytest.MonkeyPatch) -> None:
    arm = ck.CucumberArm()
    q = _q(5)
    warm = arm.jacobian(q)
    del warm
    recycled = arm.jacobian(q)
    assert _core.kin.streams_into(recycled)  # written before: the kernel streamed into it
    del recycled
    monkeypatch.setenv(ENV, "0")
    for _ in range(3):
        fresh = output_array(SHAPE)
        assert _kept() == 0 and not _core.kin.streams_into(fresh)  # never touched
        assert fresh.ctypes.data % HUGE_PAGE == 0
        del fresh
        assert _kept() == 0


def _urdf_arm() -> ck.Arm:
    return robot_arm("ur5")


@pytest.mark.parametrize("call", ["fk", "jacobian", "tool_position", "dh_fk", "dh_jacobian"])
def test_recycled_outputs_give_the_bits_of_fresh_ones(
    pool: None, monkeypatch: pytest.MonkeyPatch, call: str
) -> None:
    arm = ck.CucumberArm()
    general = ck.Arm(arm.dh)
    run = {
        "fk": arm.fk,
        "jacobian": arm.jacobian,
        "tool_position": arm.tool_position,
        "dh_fk": general.fk,
        "dh_jacobian": general.jacobian,
    }[call]
    q = _q(6, rows=400_000)  # tool_position 9.6 MB, the rest more: all pooled
    monkeypatch.setenv(ENV, "0")
    fresh = run(q)
    monkeypatch.delenv(ENV)
    for _ in range(2):
        poisoned = run(q)
        at = _address(poisoned)
        poisoned.fill(np.nan)  # whatever the kernel leaves unwritten would show
        del poisoned
        again = run(q)
        assert _address(again) == at and _same_bits(again, fresh)


def test_a_urdf_arm_on_recycled_outputs(pool: None, monkeypatch: pytest.MonkeyPatch) -> None:
    arm = _urdf_arm()
    q = np.random.default_rng(7).uniform(arm.lower, arm.upper, (80_000, arm.n))
    monkeypatch.setenv(ENV, "0")
    fk, jac = arm.fk(q), arm.jacobian(q)
    monkeypatch.delenv(ENV)
    for _ in range(2):
        a, b = arm.fk(q), arm.jacobian(q)
        a.fill(np.inf)
        b.fill(np.nan)
        del a, b
        assert _same_bits(arm.fk(q), fk) and _same_bits(arm.jacobian(q), jac)
    assert _kept() == 2


def test_a_non_finite_report_on_recycled_memory(pool: None) -> None:
    arm = ck.CucumberArm()
    q = _q(8)
    warm = arm.fk(q)
    del warm
    q[ROWS - 3, 2] = np.nan
    with pytest.raises(ck.NonFiniteError, match=r"q: .*index \(99997, 2\)"):
        arm.fk(q)
    assert _kept() == 1  # the refused call's output went back


def _accepts_dims(ndim: int) -> bool:
    try:
        np.empty((1,) * ndim)
    except ValueError:
        return False
    return True


def test_out_of_memory_names_q(pool: None, monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(MemoryError):
        _core.kin.output((1 << 45,))  # 256 TiB: no system maps it
    with pytest.raises(MemoryError):
        _core.kin.output((1 << 40, 1 << 30))  # its byte count overflows
    with pytest.raises(ValueError, match="negative"):
        _core.kin.output((4, -1))
    assert _kept() == 0
    most = next(d for d in range(1, 200) if not _accepts_dims(d + 1))  # numpy's NPY_MAXDIMS
    assert _core.kin.output((1,) * most).ndim == most
    for dims in ((), (1,) * (most + 1)):
        with pytest.raises(ValueError, match=f"1 to {most} dimensions"):  # it said 32
            _core.kin.output(dims)

    def no_memory(shape: tuple[int, ...]) -> FloatArray:
        return _core.kin.output((1 << 45, *shape))  # what a full machine answers

    monkeypatch.setattr("cukekin.model._rows.output", no_memory)
    with pytest.raises(ck.InvalidArgumentError, match=r"q"):
        ck.CucumberArm().fk(_q(11))


def _child(kept: FloatArray, q: FloatArray, expected: FloatArray, conn: object) -> None:
    arm = ck.CucumberArm()
    report = {"empty": _kept() == 0, "kept": _same_bits(kept, expected)}
    kept.fill(-7.0)  # the child's copy: the parent's stays
    again = arm.fk(q)
    report["fk"] = _same_bits(again, expected)
    del again
    report["reused"] = _kept() == 1
    conn.send(report)  # type: ignore[attr-defined]


def test_a_forked_child_and_its_parent_each_stay_correct(pool: None) -> None:
    arm = ck.CucumberArm()
    q = _q(9)
    kept = arm.fk(q)
    expected = kept.copy()
    dropped = arm.fk(_q(10))
    at = _address(dropped)
    del dropped
    assert _kept() == 1
    context = multiprocessing.get_context("fork")
    parent_end, child_end = context.Pipe()
    child = context.Process(target=_child, args=(kept, q, expected, child_end))
    child.start()
    assert parent_end.poll(TIMEOUT)
    report = parent_end.recv()
    child.join(TIMEOUT)
    assert child.exitcode == 0
    assert report == {"empty": True, "kept": True, "fk": True, "reused": True}
    assert _same_bits(kept, expected)  # the child's writes stayed in the child
    assert _kept() == 1
    again = arm.fk(q)
    assert _address(again) == at and _same_bits(again, expected)


def _run_child(script: str) -> str:
    """Run ``script`` in a fresh interpreter from the repository; its stdout (it must exit 0)."""
    child = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        cwd=Path(__file__).parents[1],
        timeout=TIMEOUT,
        check=False,
    )
    assert child.returncode == 0, (child.stdout, child.stderr)
    return child.stdout


_ADDRESS_LIMITED = """
import resource
import numpy as np
import cukekin as ck
from cukekin import _core

arm = ck.CucumberArm()
arm.jacobian(np.zeros((1000, 4)))
big = arm.jacobian(np.zeros((1_000_000, 4)))  # 192 MB: a 184 MiB block
del big  # kept
vm = next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmSize"))
resource.setrlimit(resource.RLIMIT_AS, ((vm << 10) + (50 << 20), resource.RLIM_INFINITY))
kept = _core.kin.output_pool()[0]
try:  # 67 MB: the kept block is over twice that, and 50 MB more address space are left
    small = arm.jacobian(np.zeros((350_000, 4)))
    print(kept, "ok", small.shape[0], _core.kin.output_pool()[0], flush=True)
except ck.InvalidArgumentError as exc:
    print(kept, "refused", exc, flush=True)
"""


def test_a_fresh_mapping_that_fails_unmaps_the_kept_blocks_first() -> None:
    # The address space (RLIMIT_AS), or the commit charge under vm.overcommit_memory = 2
    # (MADV_FREE pages count until the kernel takes them), is what the kept blocks take:
    # an output that fits without them was refused, "split it".
    out = _run_child(_ADDRESS_LIMITED)
    assert out.split() == ["1", "ok", "350000", "0"], out


_INTERRUPTED = """
import os, signal, threading, time
import numpy as np
import cukekin as ck
from cukekin import _core

signal.signal(signal.SIGINT, signal.default_int_handler)  # see test_kernel_interrupt.py
arm = ck.CucumberArm()
q = np.random.default_rng(0).uniform(arm.dh.lower, arm.dh.upper, (2_000_000, 4))
os.environ["CUKEKIN_OUTPUT_CACHE_MB"] = "0"
fresh = arm.jacobian(q)
del os.environ["CUKEKIN_OUTPUT_CACHE_MB"]
start = time.monotonic()
stopped = False
while not stopped and time.monotonic() - start < 60.0:
    threading.Timer(0.02, os.kill, (os.getpid(), signal.SIGINT)).start()
    try:
        while time.monotonic() - start < 60.0:
            arm.jacobian(q)  # each result dropped: the pool's memory, over and over
    except KeyboardInterrupt:
        stopped = True
kept = _core.kin.output_pool()[0]  # the interrupted call's output went back
again = arm.jacobian(q)
same = np.array_equal(again.view(np.uint64), fresh.view(np.uint64))
print("stopped" if stopped else "ran out", kept, same, flush=True)
"""


def test_ctrl_c_on_recycled_memory_gives_the_output_back() -> None:
    out = _run_child(_INTERRUPTED)
    assert out.split() == ["stopped", "1", "True"], out
