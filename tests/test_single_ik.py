"""One target per call: one kernel call that makes the IKSolution, the batch row's."""

from __future__ import annotations

import gc
import math
import pickle
import sys
import tracemalloc
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cukekin as ck
from cukekin.model._ik_solution import CucumberIKSolution, IKSolution

TARGETS = [
    [0.7, 0.2, 0.67],  # the paper's, OK
    [0.0, 0.0, 0.9],  # the base axis: SINGULAR
    [2.0, 0.0, 0.3],  # OUT_OF_REACH
    [0.6, 0.1, 0.4],  # JOINT_LIMIT
    [math.nan, 0.0, 0.5],  # NON_FINITE
    [math.inf, 0.0, 0.5],
]


def _plain_forms(point: list[float]) -> list[Any]:
    """The forms the kernel reads itself: list, tuple, float64 (3,) of any stride."""
    strided = np.zeros(6)
    strided[::2] = point
    read_only = np.array(point)
    read_only.setflags(write=False)
    return [list(point), tuple(point), np.array(point), strided[::2], read_only]


def _other_forms(point: list[float]) -> list[Any]:
    """Forms that take the validating path: other dtypes, byte orders, element types."""
    return [
        np.array(point, dtype=">f8"),
        [np.float64(v) for v in point],
        np.array([point]).T[:, 0].copy(order="F"),
    ]


def _same(one: ck.IKSolution, row: ck.IKSolution) -> None:
    """Every public attribute of a single solution equals the batch row's."""
    assert type(one) is CucumberIKSolution
    assert one.q.shape == (4,) and one.target.shape == (3,) and one.status.shape == ()
    np.testing.assert_array_equal(one.q, row.q[0])  # bit for bit, NaN rows included
    np.testing.assert_array_equal(one.target, row.target[0])
    assert int(one.status) == int(row.status[0])
    assert bool(one.ok) == bool(row.ok[0]) and one.all_ok == row.all_ok
    assert one.status_names == row.status_names[0]
    assert one.pitch == row.pitch
    np.testing.assert_array_equal(one.residual, row.residual[0])
    assert not one.q.flags.writeable and not one.target.flags.writeable


@pytest.mark.parametrize("point", TARGETS)
def test_plain_forms_equal_the_batch_row(arm: ck.CucumberArm, point: list[float]) -> None:
    row = arm.ik(np.array([point]))
    for form in _plain_forms(point):
        _same(arm.ik(form), row)
        _same(arm.ik(form, pitch=0.0), row)


@pytest.mark.parametrize("point", TARGETS[:4])
def test_other_forms_take_the_checked_path(arm: ck.CucumberArm, point: list[float]) -> None:
    row = arm.ik(np.array([point]))
    for form in _other_forms(point):
        _same(arm.ik(form), row)


@given(
    st.lists(st.floats(-1.5, 1.5), min_size=3, max_size=3),
    st.floats(-1.0, 1.0),
)
def test_kernel_built_equals_python_built(point: list[float], pitch: float) -> None:
    arm = ck.CucumberArm()
    one = arm.ik(point, pitch=pitch)
    row = arm.ik(np.array([point]), pitch=pitch)
    _same(one, row)
    # The same object the constructor makes from the kernel's numbers.
    built = CucumberIKSolution(tuple(point), tuple(one.q.tolist()), int(one.status), pitch)
    assert repr(built) == repr(one)


def test_pitch_that_is_not_a_plain_float(arm: ck.CucumberArm) -> None:
    point = [0.7, 0.2, 0.67]
    reference = arm.ik(np.array([point]), pitch=0.1)
    for pitch in (np.float64(0.1), np.array(0.1), 0.1):
        solution = arm.ik(point, pitch=pitch)
        np.testing.assert_array_equal(np.reshape(solution.q, (-1, 4))[0], reference.q[0])
    with pytest.raises(ck.InvalidArgumentError, match="pitch"):
        arm.ik(point, pitch=math.nan)
    with pytest.raises(ck.InvalidArgumentError, match="pitch"):
        arm.ik(point, pitch=math.inf)


def test_strict_and_q_near_still_checked(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.UnreachableTarget):
        arm.ik([2.0, 0.0, 0.3], strict=True)
    assert arm.ik([0.7, 0.2, 0.67], strict=True).ok
    near = arm.ik([0.7, 0.2, 0.67], q_near=[0.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(near.q, arm.ik([0.7, 0.2, 0.67]).q)


@pytest.mark.parametrize(
    ("point", "pitch"),
    [([0.7, 0.2, 0.67], 0.25), ([0.7, 0.2, 0.67], 3), ([0.7, 0.2, 1], 3), ([0.7, 0.2, 1], 0.25)],
    ids=["float-pitch", "int-pitch", "declined-int-pitch", "declined"],
)
def test_no_reference_is_leaked(arm: ck.CucumberArm, point: list[float], pitch: float) -> None:
    fk = arm._ik._fk_position
    arm.ik(point, pitch=pitch)
    gc.collect()
    before = (sys.getrefcount(fk), sys.getrefcount(pitch), sys.getrefcount(IKSolution))
    tracemalloc.start()
    for _ in range(4_000):  # a leaked solution or tuple per call: 400 kB and more
        arm.ik(point, pitch=pitch).residual  # noqa: B018 (built, used, dropped)
    gc.collect()
    current, _ = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    after = (sys.getrefcount(fk), sys.getrefcount(pitch), sys.getrefcount(IKSolution))
    assert after == before
    assert current < 60_000  # bytes: nothing per call survives it


def test_a_solution_is_collectable_and_keeps_its_referents(arm: ck.CucumberArm) -> None:
    solution = arm.ik([0.7, 0.2, 0.67])
    referents = gc.get_referents(solution)
    assert any(type(r) is tuple and len(r) == 4 for r in referents)
    assert gc.is_tracked(solution)


_SLOTS = ("_code", "_target", "_q", "_status", "_pitch", "_fk_position", "_residual")


@pytest.mark.parametrize("pitch", [0.0, -0.3, 1, -(2**53)])
def test_the_point_function_makes_the_object_fill_makes_of_the_batch_row(
    arm: ck.CucumberArm, pitch: float
) -> None:
    """The one-target entry builds its CucumberIKSolution in C: slot for slot _fill's."""
    from cukekin.model._ik_solution import _fill

    core, fk = arm._ik._core, arm._ik._fk_position
    point = arm._ik.solve_point
    for target in TARGETS:
        one = point(list(target), pitch)
        assert type(one) is CucumberIKSolution and gc.is_tracked(one)
        row_q, row_status = np.empty((1, 4)), np.empty(1, np.int8)
        core.solve(np.array([target]), np.full(1, float(pitch)), None, row_q, row_status, None)
        made = _fill(
            object.__new__(CucumberIKSolution),
            int(row_status[0]),
            tuple(target),
            tuple(row_q[0].tolist()),
            None,
            float(pitch),
            fk,
        )
        for slot in _SLOTS:
            got, want = getattr(one, slot), getattr(made, slot)
            assert type(got) is type(want), slot
            if slot in ("_target", "_q"):
                assert all(type(v) is float for v in got)
                assert np.array_equal(got, want, equal_nan=True), slot  # the batch row's bits
            else:
                assert got is want or got == want, slot
        assert one._fk_position is fk and type(one._pitch) is float
        assert repr(one) == repr(made) and pickle.loads(pickle.dumps(one)).status == one.status


def test_the_point_function_declines_what_it_does_not_read(arm: ck.CucumberArm) -> None:
    point = arm._ik.solve_point
    for target, pitch in (
        ([0.7, 0.2], 0.0),
        ([0.7, 0.2, 0.67, 0.0], 0.0),
        ([0.7, 0.2, 1], 0.0),  # an int entry: the checked path converts it
        (np.array([0.7, 0.2, 0.67], np.float32), 0.0),
        ("abc", 0.0),
        (None, 0.0),
        (TARGETS[0], True),  # a bool is no pitch here
        (TARGETS[0], np.float64(0.1)),
        (TARGETS[0], math.nan),
        (TARGETS[0], -math.inf),
        (TARGETS[0], 2**53 + 1),  # no float holds it exactly
        (TARGETS[0], 10**400),
        (TARGETS[0], None),
    ):
        assert point(target, pitch) is None, (target, pitch)
    with pytest.raises(TypeError, match="2 arguments"):
        point(TARGETS[0])  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        point(TARGETS[0], 0.0, pitch=0.0)  # type: ignore[call-arg]


def test_a_point_function_needs_a_class_with_the_slots() -> None:
    core = ck.CucumberArm()._ik._core

    class NoSlots:
        pass

    for cls in (NoSlots, int, "CucumberIKSolution"):
        with pytest.raises(ValueError, match="point_function"):
            core.point_function(cls, None)  # type: ignore[arg-type]


def test_point_functions_of_many_threads_agree(arm: ck.CucumberArm) -> None:
    import concurrent.futures

    expected = [repr(arm.ik(t)) for t in TARGETS]

    def work(_: int) -> list[str]:
        return [repr(arm.ik(t)) for t in TARGETS for _ in range(200)][::200]

    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        for got in pool.map(work, range(8)):
            assert got == expected


def test_every_construction_goes_through_the_one_constructor(
    arm: ck.CucumberArm, monkeypatch: pytest.MonkeyPatch
) -> None:
    from cukekin.model import _ik_solution as _solution

    seen: list[int] = []
    fill = _solution._fill

    def counting(solution: IKSolution, code: int, *rest: Any) -> IKSolution:
        seen.append(code)
        return fill(solution, code, *rest)

    monkeypatch.setattr(_solution, "_fill", counting)
    one = arm.ik([0.7, 0.2, 0.67])  # the kernel's single-target path: made in C, no _fill
    batch = arm.ik(np.array(TARGETS))  # the batch path
    copied = pickle.loads(pickle.dumps(one))
    row = batch[2]
    CucumberIKSolution((0.1, 0.2, 0.3), (0.0, 0.0, 0.0, 0.0), 0, 0.0)
    assert seen == [-1, 0, -1, 0]  # a batch, the one target's pickle, a row, the class
    assert type(one) is type(copied) is type(row) is CucumberIKSolution
    assert np.array_equal(copied.q, one.q) and copied.status == one.status


@pytest.mark.parametrize("form", ["array", "list", "float32", "empty"])
def test_batch_solution_of_the_kernel_equals_the_checked_constructor(
    arm: ck.CucumberArm, form: str
) -> None:
    rows = np.array(TARGETS * 3)[: 0 if form == "empty" else None]
    given: Any = {"array": rows, "list": rows.tolist(), "float32": rows.astype(np.float32)}.get(
        form, rows
    )
    kernel = arm.ik(given)
    checked = IKSolution(kernel.target, kernel.q, kernel.status, kernel.pitch)
    for name in ("target", "q", "status", "ok", "status_names"):
        np.testing.assert_array_equal(getattr(kernel, name), getattr(checked, name))
    for values in (kernel.target, kernel.q, kernel.status):
        assert not values.flags.writeable
        with pytest.raises(ValueError, match="WRITEABLE"):
            values.setflags(write=True)
        base: Any = values.base  # a plain batch's arrays lie in bytes (never writable)
        assert base is None or type(base) is bytes or not base.flags.writeable
    if isinstance(given, np.ndarray):
        assert not np.shares_memory(kernel.target, given)
        assert given.flags.writeable  # the caller's array is left as it was


@pytest.mark.parametrize(
    ("kwargs", "error", "name"),
    [
        ({"tolerance": 1e-3}, ck.InvalidArgumentError, "tolerance"),
        ({"seed": 1}, ck.InvalidArgumentError, "seed"),
        ({"seed": True}, ck.InvalidArgumentError, "seed"),
        ({"pitch": math.nan}, ck.InvalidArgumentError, "pitch"),
        ({"pitch": "0.1"}, ck.InvalidArgumentError, "pitch"),
        ({"pitch": 10**400}, ck.InvalidArgumentError, "pitch"),
        ({"pitch": [0.1, 0.2]}, ck.ShapeError, "pitch"),
        ({"q_near": [0.0, 0.0]}, ck.ShapeError, "q_near"),
        ({"q_near": [math.nan] * 4}, ck.InvalidArgumentError, "q_near"),
    ],
)
def test_the_fronts_refusals_name_the_argument(
    arm: ck.CucumberArm, kwargs: dict[str, Any], error: type[Exception], name: str
) -> None:
    with pytest.raises(error, match=rf"^{name}\b"):
        arm.ik([0.7, 0.2, 0.67], **kwargs)


@pytest.mark.parametrize(
    ("target", "error"),
    [
        ([0.7, 0.2], ck.ShapeError),
        ("abc", ck.InvalidArgumentError),
        (None, ck.InvalidArgumentError),
        ([0.7, 0.2, 1j], ck.InvalidArgumentError),
    ],
)
def test_a_target_that_is_not_one_is_refused_naming_it(
    arm: ck.CucumberArm, target: Any, error: type[Exception]
) -> None:
    with pytest.raises(error, match=r"^target\b"):
        arm.ik(target)


def test_the_fronts_signature_and_accepted_non_options_stay(arm: ck.CucumberArm) -> None:
    import inspect

    params = inspect.signature(ck.CucumberArm.ik).parameters
    assert list(params) == ["self", "target", "pitch", "q_near", "strict", "options"]
    assert [p.kind.name for p in params.values()][2:] == ["KEYWORD_ONLY"] * 3 + ["VAR_KEYWORD"]
    reference = arm.ik([0.7, 0.2, 0.67])
    for kwargs in ({"seed": 0}, {"tolerance": None}, {"strict": False}, {"q_near": None}):
        got = arm.ik([0.7, 0.2, 0.67], **kwargs)
        assert np.array_equal(got.q, reference.q) and got.status == reference.status, kwargs
    assert repr(arm.ik(target=[0.7, 0.2, 0.67])) == repr(reference)
    with pytest.raises(TypeError):
        arm.ik([0.7, 0.2, 0.67], 0.0)  # type: ignore[call-arg]  # pitch is keyword-only
    with pytest.raises(ck.UnreachableTarget):
        arm.ik([2.0, 0.0, 0.3], strict=True)
