"""The validation foundation every public entry point uses (cukekin._validate)."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tracemalloc
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cukekin as ck
from cukekin import _validate as v
from tests.robots import robot_arm

BIG = 2**1100
REAL_DTYPES = ["<f8", ">f8", "<f4", ">f4", "<f2", "<i8", ">i4", "u1", ">u2", "<i2"]


@pytest.mark.parametrize(
    "value",
    [
        *(np.float32(1.5), np.float16(1.5), np.longdouble(1.5), np.array(1.5)),
        *(np.array(1.5, ">f8"), np.array(3, ">i4"), np.int8(3), np.uint64(3)),
        *(Fraction(3, 2), 3, 1.5),
    ],
    ids=repr,
)
def test_as_float_takes_every_real_scalar(value: Any) -> None:
    number = v.as_float(value, "x")
    assert type(number) is float and number == float(value)


@pytest.mark.parametrize(
    ("value", "words"),
    [
        (True, "a real number"),
        (np.bool_(False), "a real number"),
        (1 + 0j, "a real number"),
        ("1", "a real number"),
        (None, "a real number"),
        (np.array([1.0]), "a real number"),
        (BIG, "float64's range"),
        (-BIG, "float64's range"),
        (10**5000, "float64's range"),  # beyond int's own str() limit too
        (np.array(BIG, dtype=object), "float64's range"),
        (Fraction(10**400), "float64's range"),
        (np.longdouble("1e400"), "float64's range"),
    ],
    ids=lambda x: type(x).__name__,
)
def test_as_float_refuses_with_the_argument_named(value: Any, words: str) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^pitch: expected ") as info:
        v.as_float(value, "pitch")
    assert words in str(info.value)
    assert isinstance(info.value, ValueError)


def test_as_float_signs_and_ranges() -> None:
    with pytest.raises(ck.NonFiniteError, match=r"^t0"):
        v.as_float(math.nan, "t0")
    with pytest.raises(ck.InvalidArgumentError, match=r"> 0 s"):
        v.as_float(0.0, "period", positive=True, unit="s")
    with pytest.raises(ck.InvalidArgumentError, match=">= 0"):
        v.as_float(-1e-300, "x", nonnegative=True)
    with pytest.raises(ck.InvalidArgumentError, match=r"in \[1, 2\]"):
        v.as_float(2.5, "x", minimum=1.0, maximum=2.0)
    assert v.as_float(5e-324, "x", positive=True) == 5e-324
    assert v.as_float(1.7976931348623157e308, "x") == 1.7976931348623157e308


@given(
    hnp.arrays(
        dtype=st.sampled_from(REAL_DTYPES),
        shape=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4),
    )
)
def test_as_float_array_reads_any_real_dtype_and_byte_order(array: np.ndarray) -> None:
    if array.dtype.kind == "f" and not np.isfinite(array).all():
        with pytest.raises(ck.NonFiniteError, match=r"^x: "):
            v.as_float_array(array, "x")
        return
    before = array.copy()
    result = v.as_float_array(array, "x")
    assert result.dtype == np.dtype(np.float64) and result.dtype.isnative
    assert result.shape == array.shape
    np.testing.assert_array_equal(result, array.astype(np.float64))
    np.testing.assert_array_equal(array, before)


def test_as_float_array_objects_and_big_ints() -> None:
    np.testing.assert_array_equal(
        v.as_float_array(np.array([1, 2.5, Fraction(1, 4)], dtype=object), "q"), [1, 2.5, 0.25]
    )
    for value in ([BIG, 1.0], [BIG], np.array([BIG, 1.0], dtype=object), [[0.0, 0.0], [BIG, 0]]):
        with pytest.raises(ck.InvalidArgumentError, match=r"^q: .*float64's range"):
            v.as_float_array(value, "q")
    with pytest.raises(ck.InvalidArgumentError, match=r"^q: .*index \(1,\)"):
        v.as_float_array(np.array([1.0, np.longdouble("1e400")], dtype=np.longdouble), "q")
    with pytest.raises(ck.InvalidArgumentError, match="str 'a' in an array of objects"):
        v.as_float_array(np.array([1.0, "a"], dtype=object), "q")
    with pytest.raises(ck.InvalidArgumentError, match="bool True in an array of objects"):
        v.as_float_array(np.array([1.0, True], dtype=object), "q")


@pytest.mark.parametrize(
    "value",
    [
        None,
        "0.5",
        b"0.5",
        np.array([True, False]),
        np.array([1j]),
        np.array(["1"]),
        [[1.0, 2.0], [3.0]],
        np.array(["2020-01-01"], dtype="datetime64[D]"),
        {"a": 1.0},
    ],
    ids=lambda x: type(x).__name__,
)
def test_as_float_array_refuses_non_reals(value: Any) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^target: expected real numbers"):
        v.as_float_array(value, "target", last=3)


def test_as_float_array_shapes_and_finiteness() -> None:
    with pytest.raises(ck.ShapeError, match=r"^q: .*shape \(\)"):
        v.as_float_array(np.array(1.0), "q", last=4)
    with pytest.raises(ck.NonFiniteError, match=r"^q: expected finite numbers, got inf at index"):
        v.as_float_array([[0.0, 1.0], [math.inf, 0.0]], "q")
    assert math.isnan(v.as_float_array([math.nan], "q", finite=False)[0])
    assert v.as_float_array(np.array(0.5), "x").shape == ()


def test_as_vector_is_one_owned_read_only_copy() -> None:
    source = np.array([0.1, 0.2, 0.3, 0.4])
    vector = v.as_vector(source, "q", 4)
    assert not np.shares_memory(vector, source) and not vector.flags.writeable
    with pytest.raises(ValueError, match="WRITEABLE"):
        vector.setflags(write=True)
    np.testing.assert_array_equal(v.as_vector(np.float32(2.0), "vmax", 4, broadcast=True), 2.0)
    np.testing.assert_array_equal(v.as_vector(np.array([1, 2, 3], ">i2"), "p", 3), [1, 2, 3])
    with pytest.raises(ck.ShapeError, match=r"^vmax: expected a scalar or 4 values, got shape"):
        v.as_vector([1.0, 2.0], "vmax", 4, broadcast=True)
    with pytest.raises(ck.ShapeError, match=r"^q: expected 4 joint angles \[rad\]"):
        v.as_vector(0.5, "q", 4, expected="4 joint angles [rad]")
    with pytest.raises(ck.NonFiniteError, match=r"^position"):
        v.as_vector([0.0, math.nan, 0.0], "position", 3)


def _rotation_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0, 0.1], [s, c, 0, 0.2], [0, 0, 1, 0.3], [0, 0, 0, 1]])


def test_rotation_tolerance_from_the_dtype() -> None:
    eps64, eps32 = np.finfo(np.float64).eps, np.finfo(np.float32).eps
    assert v.rotation_tolerance(np.float64) == v.TRANSFORM_EPS_FACTOR * eps64
    assert v.rotation_tolerance(np.dtype(">f8")) == v.TRANSFORM_EPS_FACTOR * eps64
    assert v.rotation_tolerance(np.int64) == v.TRANSFORM_EPS_FACTOR * eps64
    assert v.rotation_tolerance(np.longdouble) == v.TRANSFORM_EPS_FACTOR * eps64
    assert v.rotation_tolerance(np.float32) == v.TRANSFORM_EPS_FACTOR * eps32
    assert v.rotation_tolerance(np.float16) == v.TRANSFORM_EPS_FACTOR * eps32


def test_as_transform_is_the_one_transform_check() -> None:
    exact = _rotation_z(0.7)
    transform = v.as_transform(exact, "base")
    np.testing.assert_array_equal(transform, exact)
    assert not np.shares_memory(transform, exact) and not transform.flags.writeable
    single = exact.astype(np.float32)  # float32 rounding: accepted at float32's tolerance
    np.testing.assert_allclose(v.as_transform(single, "base"), exact, atol=1e-7)
    with pytest.raises(ck.InvalidArgumentError, match=r"^base: .*\|R R\^T - I\| = "):
        v.as_transform(single.astype(np.float64), "base")  # but not once called float64
    mirrored = exact.copy()
    mirrored[:, 0] *= -1.0
    mirrored[3, 0] = 0.0
    with pytest.raises(ck.InvalidArgumentError, match="det R = -1"):
        v.as_transform(mirrored, "tool")
    lifted = exact.copy()
    lifted[3, 3] = 1.0 + 1e-16 * 8
    with pytest.raises(ck.InvalidArgumentError, match=r"^tool: expected last row \[0, 0, 0, 1\]"):
        v.as_transform(lifted, "tool")
    with pytest.raises(ck.ShapeError, match=r"^tool: expected shape \(4, 4\)"):
        v.as_transform(np.eye(3), "tool")
    with pytest.raises(ck.NonFiniteError, match=r"^tool"):
        v.as_transform(np.full((4, 4), math.nan), "tool")


def test_as_int_and_as_length() -> None:
    assert v.as_int(np.int8(3), "n") == 3 and v.as_int(np.array(7, ">i8"), "n") == 7
    for bad in (True, 3.0, "3", None, np.array([3]), 2.5):
        with pytest.raises(ck.InvalidArgumentError, match=r"^samples: expected an integer"):
            v.as_int(bad, "samples", minimum=2)
    with pytest.raises(ck.InvalidArgumentError, match="from 2 to 5, got int 6"):
        v.as_int(6, "samples", minimum=2, maximum=5)
    with pytest.raises(ck.InvalidArgumentError, match="about 332 digits"):
        v.as_int(BIG, "seed", maximum=2**64)
    assert v.as_length(v.MIN_LENGTH, "l1") == v.MIN_LENGTH
    assert v.as_length(np.float32(0.25), "l1") == 0.25
    for bad in (0.0, -0.1, 1e200, np.nextafter(v.MAX_LENGTH, math.inf)):
        with pytest.raises(ck.InvalidArgumentError, match=r"^l2: expected a length from 1e-06"):
            v.as_length(bad, "l2")


def test_frozen_arrays_cannot_be_made_writable() -> None:
    mine = np.zeros(3)
    locked = v.frozen(mine)
    for array in (locked, v.frozen_copy([1.0, 2.0])):
        assert not array.flags.writeable
        with pytest.raises(ValueError, match="WRITEABLE"):
            array.setflags(write=True)
    theirs = np.zeros(3)
    copy = v.frozen_copy(theirs)
    assert not np.shares_memory(copy, theirs) and theirs.flags.writeable
    view = v.frozen(mine)  # frozen locks the array it is given: only for our own arrays
    assert np.shares_memory(view, mine) and not mine.flags.writeable


class _BrokenRepr:
    def __repr__(self) -> str:
        raise RuntimeError("no repr")


def test_describe_never_raises() -> None:
    assert v.describe(_BrokenRepr()) == "_BrokenRepr <unprintable>"
    assert v.describe(10**5000) == "int of about 5001 digits"
    assert v.describe(np.zeros((2, 3), ">f4")) == "array of dtype >f4 and shape (2, 3)"
    assert v.describe("x" * 100).endswith("...") and len(v.describe("x" * 100)) < 70


def _unaligned(values: np.ndarray) -> np.ndarray:
    """A C-contiguous float64 copy of ``values`` at an odd address (issue 24 rel 3)."""
    buffer = bytearray(values.nbytes + 1)
    array = np.ndarray(values.shape, np.float64, buffer=buffer, offset=1)
    array[...] = values
    assert array.flags.c_contiguous and not array.flags.aligned
    return array


def test_unaligned_arrays_get_the_aligned_answer(arm: ck.CucumberArm) -> None:
    from tests.robots import robot_arm

    q = np.array([[0.1, 0.2, -0.3, 0.4], [0.3, -0.2, 0.1, 0.0]])
    dh = ck.Arm(arm.dh)
    ur5 = robot_arm("ur5")
    q6 = np.full((2, 6), 0.3)
    targets = arm.tool_position(q)
    calls = [
        (arm.fk, q),
        (arm.jacobian, q),
        (arm.tool_position, q),
        (arm.fk, q[0]),
        (dh.fk, q),
        (dh.jacobian, q[0]),
        (ur5.fk, q6),  # the chain kernels
        (ur5.jacobian, q6[0]),
        (lambda t: arm.ik(t).q, targets),  # the closed form
        (lambda t: arm.ik(t, q_near=_unaligned(q)).q, targets),
        (lambda q0: ck.cycloidal(q0, q0 + 0.5, 1.0, np.linspace(0, 1, 5)).q, q[0]),
    ]
    for call, values in calls:
        np.testing.assert_array_equal(call(_unaligned(values)), call(values))


def test_a_huge_broadcast_fails_at_once(arm: ck.CucumberArm) -> None:
    """Issue 24 rel 13: 2**42 numbers used to spin for minutes in the finiteness check."""
    huge = np.broadcast_to(np.zeros(4), (2**40, 4))
    with pytest.raises(ck.ShapeError, match=r"^q: expected at most 4294967296 numbers"):
        arm.fk(huge)
    with pytest.raises(ck.ShapeError, match=r"^target: expected at most"):
        arm.ik(np.broadcast_to(np.zeros(3), (2**40, 3)))
    with pytest.raises(ck.ShapeError, match=r"^q: expected at most"):
        ck.Arm(arm.dh).fk(huge)


def test_check_rotations_names_the_row() -> None:
    poses = np.tile(np.eye(4), (2, 3, 1, 1))
    poses[1, 2, :3, :3] = np.diag([1.0, 1.0, -1.0])  # a reflection: det -1
    poses[0, 1] = np.nan  # skipped: a batch gives it a status
    with pytest.raises(ck.InvalidArgumentError, match=r"det R = -1 at index \(1, 2\)"):
        v.check_rotations(poses, "target")
    poses[1, 2] = np.eye(4)
    poses[1, 0, 3, 3] = 2.0
    with pytest.raises(ck.InvalidArgumentError, match=r"^target: expected last row"):
        v.check_rotations(poses, "target")
    poses[1, 0, 3, 3] = 1.0
    v.check_rotations(poses, "target")


def test_read_text_capped_reads_and_refuses(tmp_path: Any) -> None:
    good = tmp_path / "good.txt"
    good.write_text("héllo")
    kwargs: dict[str, Any] = {"cap": 6, "cap_name": "MAX_X"}
    assert v.read_text_capped(good, "src", "a file", **kwargs) == "héllo"
    long = tmp_path / "long.txt"
    long.write_bytes(b"x" * 7)
    bad = tmp_path / "bad.txt"
    bad.write_bytes(b"\xff\xfe")
    cases: list[tuple[object, str]] = [
        (long, "MAX_X = 6 bytes"),
        (bad, "UTF-8"),
        (tmp_path / "missing.txt", "missing.txt"),
        ("a\0b", "NUL"),
        (b"a\0b", "os.PathLike"),
        (3, "os.PathLike"),
        (None, "os.PathLike"),
    ]
    for path, words in cases:
        with pytest.raises(ck.InvalidArgumentError, match="src") as info:
            v.read_text_capped(path, "src", "a file", **kwargs)
        assert words in str(info.value)


def test_read_text_capped_reads_no_more_than_the_cap() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="MAX_X = 1024 bytes"):
        v.read_text_capped("/dev/zero", "src", "a file", cap=1024, cap_name="MAX_X")


@pytest.mark.parametrize(
    ("load", "cap_name"),
    [
        (ck.Scene.load, "MAX_SCENE_BYTES"),
        (ck.Calibration.load, "MAX_CALIBRATION_BYTES"),
        (ck.load_dh_table, "MAX_URDF_BYTES"),
        (lambda path: ck.Arm.from_urdf(path, "tool"), "MAX_URDF_BYTES"),
    ],
)
def test_every_file_reader_names_its_cap(load: Any, cap_name: str) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=cap_name):
        load("/dev/zero")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_fifo_is_refused_at_once_not_waited_on(tmp_path: Path) -> None:
    fifo = tmp_path / "arm.urdf"
    os.mkfifo(fifo)
    code = (
        "import sys, cukekin as ck\n"
        "try:\n"
        f"    ck.Arm.from_urdf({str(fifo)!r}, 'tool')\n"
        "except ck.InvalidArgumentError as e:\n"
        "    sys.exit(0 if 'not a pipe' in str(e) else 1)\n"
        "sys.exit(2)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], timeout=60, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr


def test_a_folder_is_named_as_one(tmp_path: Path) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="not a pipe, socket or folder"):
        v.read_text_capped(tmp_path, "path", "a file", cap=1024, cap_name="MAX_X")


def test_machine_memory_is_the_systems(monkeypatch: pytest.MonkeyPatch) -> None:
    expected = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    monkeypatch.setattr(v, "CGROUP_LIMITS", ())
    v.machine_memory.cache_clear()
    try:
        assert v.machine_memory() == expected > 0
    finally:
        v.machine_memory.cache_clear()


def test_machine_memory_is_a_containers_cgroup_limit_below_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A container of 1 GiB on a larger machine: a batch of 2 GiB ends in the cgroup's OOM
    killer, so the limit is the memory. "max" (v2) and v1's 2**63 - 4096 set none, a limit
    above the physical memory changes nothing, and an unreadable file is no limit."""
    physical = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    v2, v1 = tmp_path / "memory.max", tmp_path / "memory.limit_in_bytes"
    monkeypatch.setattr(v, "CGROUP_LIMITS", (str(v2), str(v1), str(tmp_path / "absent")))
    cases = [
        ("1073741824\n", "9223372036854771712\n", 1 << 30),
        ("max\n", "9223372036854771712\n", physical),
        ("max\n", "536870912\n", 1 << 29),
        (f"{4 * physical}\n", "", physical),
        ("", "garbage", physical),
    ]
    try:
        for two, one, expected in cases:
            v2.write_text(two)
            v1.write_text(one)
            v.machine_memory.cache_clear()
            assert v.machine_memory() == expected, (two, one)
    finally:
        v.machine_memory.cache_clear()


def _small_machine(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(v, "machine_memory", lambda: 1 << 30)  # a 1 GiB machine


def test_a_batch_beyond_the_machines_memory_is_refused_before_allocation(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Under Linux's overcommit a batch larger than the memory was handed its arrays and the
    kernel's writes ended the process (the OOM killer: 2**28 UR5 targets take ~19 GB). On a
    1 GiB machine: the UR5's IK of 2**25 targets (3 GB of arrays), the cucumber arm's FK of
    2**24 configurations (2 GiB of transforms) and a result array beyond it are refused at
    once, named, before anything is allocated (a broadcast view costs nothing)."""
    _small_machine(monkeypatch)
    ur5 = robot_arm("ur5")
    targets = np.broadcast_to(np.array([0.3, 0.1, 0.4]), (1 << 25, 3))
    tracemalloc.start()
    try:
        with pytest.raises(ck.InvalidArgumentError, match=r"^target: .*memory"):
            ur5.ik(targets)
        q = np.broadcast_to(np.zeros(4), (1 << 24, 4))
        with pytest.raises(ck.InvalidArgumentError, match=r"^q: .*memory"):
            ck.CucumberArm().fk(q)
        with pytest.raises(ck.InvalidArgumentError, match=r"^q: .*memory"):
            v.result_array((1 << 27, 2))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 64 << 20
    # Below the memory they run: 1000 targets, 1000 configurations.
    assert ur5.ik(targets[:1000]).q.shape == (1000, ur5.n)
    assert ck.CucumberArm().fk(q[:1000]).shape == (1000, 4, 4)


def test_refuse_beyond_memory_passes_where_the_system_does_not_say(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(v, "machine_memory", lambda: 0)
    v.refuse_beyond_memory("q", 1 << 60, (1 << 57,))  # no figure: nothing refused
    _small_machine(monkeypatch)
    v.refuse_beyond_memory("q", 1 << 30, (1 << 27,))  # exactly the memory: kept
    with pytest.raises(ck.InvalidArgumentError, match=r"^q: .*\(134217729,\) \(1073741832 bytes\)"):
        v.refuse_beyond_memory("q", (1 << 30) + 8, ((1 << 27) + 1,))


def _measured_calls() -> dict[str, Any]:
    """Calls over ``1 << 14`` rows of broadcast (or plain) input, each batch's arrays the
    refusal must count: review ``rev-ik7`` found each counting a fraction of them."""
    n = 1 << 14
    cucumber, ur5 = ck.CucumberArm(), robot_arm("ur5")
    point = np.array([0.3, 0.1, 0.4])

    def spread(a: Any) -> np.ndarray:
        return np.broadcast_to(a, (n, *np.shape(a)))

    quick: dict[str, Any] = {"max_iterations": 1, "restarts": 0}
    plain = np.tile(point, (n, 1))  # made here: the input is not the call's
    return {
        "cucumber ik, plain": lambda: cucumber.ik(plain),
        "cucumber ik": lambda: cucumber.ik(spread(point)),
        "cucumber ik, q_near": lambda: cucumber.ik(spread(point), q_near=spread(np.zeros(4))),
        "cucumber ik, pitches": lambda: cucumber.ik(spread(point), pitch=spread(0.1)),
        "cucumber ik_all": lambda: cucumber.ik_all(spread(point)),
        "ur5 ik, positions": lambda: ur5.ik(spread(point), **quick),
        "ur5 ik, q_near": lambda: ur5.ik(spread(point), q_near=spread(np.zeros(6)), **quick),
        "ur5 ik, poses": lambda: ur5.ik(spread(ur5.fk(np.zeros(6))), **quick),
        "ur5 fk": lambda: ur5.fk(spread(np.zeros(6))),
        "ur5 jacobian": lambda: ur5.jacobian(spread(np.zeros(6))),
        "cucumber fk": lambda: cucumber.fk(spread(np.zeros(4))),
        "cucumber jacobian": lambda: cucumber.jacobian(spread(np.zeros(4))),
        "cucumber tool_position": lambda: cucumber.tool_position(spread(np.zeros(4))),
    }


@pytest.mark.parametrize("call", sorted(_measured_calls()))
def test_the_refusal_counts_every_array_of_the_batch(
    call: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The bytes a call allocates (tracemalloc's peak) on a machine of 0.9 times that are
    refused, named, before allocation; on one of twice that the call runs. The cucumber
    arm's IK counted its angles alone (a third to a seventh of its arrays; the plain kernel
    nothing), ik_all a third, the UR5's IK under half, and FK, Jacobians and tool
    positions the output alone, not the contiguous copy of a broadcast ``q``."""
    run = _measured_calls()[call]
    run()  # caches (the seed bank, the chain) are not the batch's
    tracemalloc.start()
    try:
        run()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    monkeypatch.setattr(v, "machine_memory", lambda: int(0.9 * peak))
    with pytest.raises(ck.InvalidArgumentError, match=r"^(target|q): .*memory"):
        run()
    monkeypatch.setattr(v, "machine_memory", lambda: 2 * peak)
    run()


def test_a_float32_broadcast_beyond_the_cap_is_refused_before_its_copy() -> None:
    """2**40 rows of float32 (a broadcast view): the float64 copy (48 TiB) was made before
    the MAX_ELEMENTS cap was checked, and numpy's own MemoryError escaped."""
    q = np.broadcast_to(np.zeros(6, np.float32), (1 << 40, 6))
    with pytest.raises(ck.ShapeError, match=r"^q: "):
        robot_arm("ur5").fk(q)


def test_size_of_tells_no_size_for_what_is_not_an_array() -> None:
    assert v.size_of(np.zeros((3, 4))) == 12
    assert v.size_of([[1.0, 2.0], [3.0, 4.0]]) == 4
    assert v.size_of([[1.0], [2.0, 3.0]]) == 0  # ragged: its own check names it
    assert ck.CucumberArm().ik([0.3, 0.1, 0.4], q_near=np.zeros(4)).q.shape == (4,)
