"""Large outputs of the batch kernels (src/core/common/stream.hpp): how they are stored.

An output of at least ``STREAM_BYTES`` whose memory was written before is written with
streaming stores (64-byte ones on the AVX-512 path, 16-byte ones at a misaligned head
and tail); a fresh one, and a small one, with ordinary stores. The stores move numbers,
never compute them: every way gives the bits of the small, unstreamed batches, on every
SIMD path, at every alignment of the output; the public calls' results stay ordinary
numpy arrays.
"""

from __future__ import annotations

import mmap
import os
import resource
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin import _core
from cukekin._typing import FloatArray
from cukekin.model._rows import HUGE_PAGE, output_array

ORDER = ["scalar", "avx2", "avx512"]
PATHS = ORDER[: ORDER.index(_core.simd_cpu()) + 1]

# Each big-batch kernel into a fresh output, a written one and written ones at each
# 8-byte offset within a cache line, checked against the same rows in small batches
# (never streamed); prints one hash of all the outputs for the comparison across paths.
CHECK = textwrap.dedent(
    """
    import hashlib
    import numpy as np
    import cukekin as ck
    from cukekin import _core
    from cukekin.model._kinematics import dh_kernel

    arm = ck.CucumberArm()
    rows = 70_001  # FK's 128 bytes a row: 9 MB, over STREAM_BYTES
    q = np.random.default_rng(11).uniform(-3.0, 3.0, (rows, 4))
    q[::4099] *= 1e7  # beyond the vectorised sine's bound
    dh = dh_kernel(ck.Arm(arm.dh).dh)
    urdf = ck.Arm.from_urdf(ck.to_urdf(arm.dh), tool_frame="tool")
    frame = urdf.tool_frame_id
    kernels = {
        "fk": (arm._kin.fk, (4, 4)), "jacobian": (arm._kin.jacobian, (6, 4)),
        "dh_fk": (dh.fk, (4, 4)), "dh_jacobian": (dh.jacobian, (6, 4)),
        "chain_fk": (lambda q, out: urdf._core.fk(frame, q, out), (4, 4)),
        "chain_jacobian": (lambda q, out: urdf._core.jacobian(frame, q, out), (6, 4)),
    }
    def in_small_batches(kernel, shape):
        parts = []
        for part in np.array_split(q, 100):  # 700 rows: far below STREAM_BYTES
            parts.append(np.empty((len(part), *shape)))
            assert kernel(part, parts[-1]) == -1
        return np.concatenate(parts)

    digest = hashlib.sha256()
    for name, (kernel, shape) in kernels.items():
        small = in_small_batches(kernel, shape)
        fresh = np.empty((rows, *shape))  # untouched, or heap memory that malloc reuses
        assert kernel(q, fresh) == -1
        assert fresh.tobytes() == small.tobytes(), (name, "fresh")
        size = rows * int(np.prod(shape))
        raw = np.full(size + 64, np.pi)
        skip = (-raw.ctypes.data % 64) // 8
        for offset in range(8):
            out = raw[skip + offset : skip + offset + size].reshape(rows, *shape)
            assert _core.kin.streams_into(out), (name, offset)
            assert kernel(q, out) == -1
            assert out.tobytes() == small.tobytes(), (name, offset)
            raw.fill(np.pi)  # written again: the next offset streams too
        assert (raw[: skip] == np.pi).all() and (raw[skip + 8 + size :] == np.pi).all()
        digest.update(small.tobytes())
    print(ck.simd_path(), digest.hexdigest())
    """
)


def _run(simd: str) -> str:
    env = dict(os.environ, CUKEKIN_SIMD=simd)
    run = subprocess.run(
        [sys.executable, "-c", CHECK], env=env, capture_output=True, text=True, check=False
    )
    assert run.returncode == 0, run.stderr
    return run.stdout.split()[-1] if run.stdout.startswith(simd) else run.stdout


def test_streamed_fresh_and_misaligned_outputs_give_the_same_bits_on_every_path() -> None:
    hashes = {path: _run(path) for path in PATHS}
    assert len(set(hashes.values())) == 1, hashes


def _fragment_the_heap() -> FloatArray:
    """Leave a free 67 MB run of heap chunks (malloc's own, under its mmap threshold).

    glibc serves a request from its free chunks before it maps any memory, however large
    the request: after this, ``np.empty`` of 51 MB returns touched heap memory (as in a
    long test process, where this test failed under ``make pytest``), so that a test
    wanting untouched pages must map them itself. Returns the guard that keeps the run
    from being trimmed.
    """
    parts = [np.ones(12_000) for _ in range(700)]  # 96 kB each: heap chunks
    guard = np.ones(12_000)
    del parts
    return guard


def _fresh(shape: tuple[int, ...]) -> FloatArray:
    """An untouched float64 array of ``shape``: an anonymous mapping of its own."""
    size = int(np.prod(shape)) * 8
    if size < mmap.PAGESIZE:
        return np.empty(shape)
    out: FloatArray = np.frombuffer(mmap.mmap(-1, size), dtype=np.float64).reshape(shape)
    return out


@pytest.mark.parametrize("shape", [(1, 6, 4), (40_000, 6, 4), (400_000, 4, 4)])
def test_streaming_is_for_big_outputs_written_before(shape: tuple[int, ...]) -> None:
    big = np.prod(shape) * 8 >= _core.kin.STREAM_BYTES
    guard = _fragment_the_heap()
    out = _fresh(shape)
    if big:
        assert not _core.kin.streams_into(out)  # fresh pages: ordinary stores
    out.fill(0.0)
    assert _core.kin.streams_into(out) == big
    assert not _core.kin.streams_into(np.empty(0))
    assert not _core.kin.streams_into(out[:1])
    del guard


@pytest.mark.parametrize("rows", [1, 8, 64, 100_000, 1_000_001])
@pytest.mark.parametrize("call", ["fk", "jacobian", "tool_position"])
def test_the_public_results_stay_ordinary_arrays(rows: int, call: str) -> None:
    arm = ck.CucumberArm()
    q = np.random.default_rng(rows).uniform(arm.dh.lower, arm.dh.upper, (rows, 4))
    got = getattr(arm, call)(q)
    tail = {"fk": (4, 4), "jacobian": (6, 4), "tool_position": (3,)}[call]
    assert got.shape == (rows, *tail) and got.dtype == np.float64
    assert got.strides == np.empty((rows, *tail)).strides
    assert got.flags.c_contiguous and got.flags.writeable and got.flags.aligned
    assert not got.flags.owndata and got.base is not None
    if got.nbytes >= _core.kin.STREAM_BYTES:  # on the output pool's memory (model/_rows.py)
        assert got.ctypes.data % HUGE_PAGE == 0
        owner = got.base
        while isinstance(owner, np.ndarray):
            owner = owner.base
        assert type(owner).__name__ == "PyCapsule"  # gives the mapping back when it dies
    else:
        assert got.base.flags.owndata and got.base.nbytes == got.nbytes
    got[...] = 0.0  # writeable, and no other result shares its memory
    assert not np.shares_memory(got, getattr(arm, call)(q))


def _huge_pages_on() -> bool:
    try:
        mode = Path("/sys/kernel/mm/transparent_hugepage/enabled").read_text()
    except OSError:
        return False
    return "[never]" not in mode


@pytest.mark.parametrize("rows", [43_690, 43_691, 200_000, 1_000_001])
def test_large_outputs_start_on_a_huge_page(rows: int) -> None:
    out = output_array((rows, 6, 4))
    big = out.nbytes >= _core.kin.STREAM_BYTES
    if big:
        assert out.ctypes.data % HUGE_PAGE == 0
    else:
        assert out.base is None or out.base.nbytes == out.nbytes
    assert out.flags.c_contiguous and out.flags.writeable and out.shape == (rows, 6, 4)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    out.fill(1.0)
    faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before
    # Over glibc's largest mmap threshold (32 MB) the memory is a fresh mapping: one fault
    # a huge page where the system gives them (numpy asks for them, madvise), not ~500 4 kB
    # ones for the unaligned head and tail (tests/test_kin_stream.py's docstring).
    if out.nbytes > 32 << 20 and _huge_pages_on():
        assert faults <= -(-out.nbytes // HUGE_PAGE) + 8, faults


def test_a_refused_output_names_q_and_allocates_nothing() -> None:
    from cukekin._validate import MAX_ELEMENTS

    with pytest.raises(ck.InvalidArgumentError, match="q"):
        output_array((MAX_ELEMENTS // 24 + 1, 6, 4))


def test_a_streamed_cycloid_gives_the_bits_of_small_ones() -> None:
    # 2000 moves x 4 joints x 301 samples x 3 arrays x 8 bytes: 58 MB, streamed (its
    # 64-byte stores on the AVX-512 path) where its pieces of 20 moves are not.
    rng = np.random.default_rng(5)
    qf = rng.uniform(-1.0, 1.0, (2000, 4))
    t = np.linspace(0.0, 2.0, 301)
    big = ck.cycloidal(np.zeros(4), qf, 2.0, t)
    for lo in range(0, 2000, 20):
        part = ck.cycloidal(np.zeros(4), qf[lo : lo + 20], 2.0, t)
        for name in ("q", "dq", "ddq"):
            whole = getattr(big, name)[lo : lo + 20]
            assert whole.tobytes() == getattr(part, name).tobytes(), (name, lo)
