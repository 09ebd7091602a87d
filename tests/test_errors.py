"""Errors: one root, only bad arguments are ValueErrors, data carried, messages that never fail."""

from __future__ import annotations

import math
import multiprocessing
import pickle
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cukekin as ck
from cukekin import canbus
from cukekin._errors import StreamReportLike

EXCEPTIONS = sorted(
    (
        obj
        for name in ck.__all__
        if isinstance(obj := getattr(ck, name), type) and issubclass(obj, BaseException)
    ),
    key=lambda cls: cls.__name__,
)
BAD_ARGUMENTS = {ck.InvalidArgumentError, ck.ShapeError, ck.NonFiniteError, ck.BatchIndexError}


class _BrokenRepr:
    def __repr__(self) -> str:
        raise RuntimeError("no repr")


JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(),
    st.just(2**1100),
    st.floats(),
    st.complex_numbers(),
    st.text(max_size=5),
    st.binary(max_size=3),
    st.lists(st.floats(), max_size=4),
    st.sampled_from(
        [np.array([1.0, np.nan]), np.array(0.5), np.float32(1.5), object(), _BrokenRepr(), {}]
    ),
)


def test_the_root_is_an_exception_not_a_value_error() -> None:
    assert ck.CukekinError.__bases__ == (Exception,)
    assert not issubclass(ck.CukekinError, ValueError)


@pytest.mark.parametrize("cls", EXCEPTIONS, ids=lambda cls: cls.__name__)
def test_only_the_bad_argument_family_is_a_value_error(cls: type[BaseException]) -> None:
    assert issubclass(cls, ck.CukekinError)
    assert issubclass(cls, ValueError) == (cls in BAD_ARGUMENTS)
    assert issubclass(cls, ck.InvalidArgumentError) == (cls in BAD_ARGUMENTS)


def test_a_bus_failure_is_not_caught_as_a_bad_value() -> None:
    with pytest.raises(ck.BusError):
        try:
            raise ck.BusError("bus off")
        except ValueError:  # pragma: no cover - what re-rooting prevents
            pytest.fail("a BusError was caught by `except ValueError`")
    with pytest.raises(ValueError, match=r"^q: expected"):  # bad arguments still are
        ck.CucumberArm().fk([0.0, 0.0])


def test_invalid_argument_names_argument() -> None:
    err = ck.ShapeError("q", "shape (..., 4)", "shape (3,)")
    assert str(err) == "q: expected shape (..., 4), got shape (3,)"
    assert (err.argument, err.expected, err.got) == ("q", "shape (..., 4)", "shape (3,)")
    assert isinstance(err, ck.InvalidArgumentError)


@pytest.mark.parametrize(
    ("call", "argument"),
    [
        (lambda: ck.CucumberArm(l2=1e200), "l2"),
        (lambda: ck.CucumberArm(l1=2**1100), "l1"),
        (lambda: ck.CucumberArm().ik([0.7, 0.2, 0.67], pitch=2**1100), "pitch"),
        (lambda: ck.workspace_boundary(ck.CucumberArm(), pitch=2**1100), "pitch"),
        (lambda: ck.workspace_boundary(ck.Arm(ck.CucumberArm().dh)), "arm"),  # type: ignore[arg-type]
        (
            lambda: ck.estimate_joint_offsets(ck.CucumberArm(), np.zeros((0, 4)), q_measured=[]),
            "q_command",
        ),
        (lambda: ck.CucumberArm().fk(np.array([2**1100, 0, 0, 0], dtype=object)), "q"),
        (lambda: ck.CucumberArm().fk([2**1100, 0.0, 0.0, 0.0]), "q"),
    ],
)
def test_messages_start_with_the_argument(call: Any, argument: str) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        call()
    assert str(info.value).startswith(f"{argument}: expected ")
    assert info.value.argument == argument


def test_joint_limit_error_carries_data() -> None:
    err = ck.JointLimitError("elbow", 0.5, -1.5, 0.0)
    assert (err.joint, err.value, err.lower, err.upper) == ("elbow", 0.5, -1.5, 0.0)
    assert "elbow" in str(err) and "0.5" in str(err)
    assert not isinstance(err, ValueError)


def test_the_root_prints_a_message_whose_repr_raises() -> None:
    # The root keeps the caller's message object; printing it must not raise.
    assert str(ck.CukekinError(_BrokenRepr())) == "<unprintable _BrokenRepr>"
    assert str(ck.CukekinError("Pinocchio failed")) == "Pinocchio failed"


def test_joint_limit_error_names_the_argument() -> None:
    err = ck.JointLimitError("elbow", 0.5, -1.5, 0.0, argument="q_start")
    assert str(err).startswith("q_start: joint 'elbow': 0.5 rad") and err.argument == "q_start"
    assert ck.JointLimitError("elbow", 0.5, -1.5, 0.0).argument is None
    with pytest.raises(ck.JointLimitError, match=r"^q_start: joint 'waist'"):
        ck.line_move(ck.CucumberArm(), [2.0, 0.5, -0.5, 0.0], [0.7, 0.2, 0.67])


def test_unreachable_target_carries_data() -> None:
    err = ck.UnreachableTarget((1.0, 2.0, 3.0), "too far", joint="wrist", limit=(-1.0, 1.0))
    assert err.target == (1.0, 2.0, 3.0)
    assert err.joint == "wrist" and err.limit == (-1.0, 1.0)
    assert "too far" in str(err)
    assert ck.UnreachableTarget(np.array([1, 2, 3]), "r").target == (1.0, 2.0, 3.0)


def test_ik_not_converged_tells_the_fix() -> None:
    err = ck.IKNotConverged(1e-3, 50)
    assert err.residual == 1e-3 and err.iterations == 50
    assert "max_iterations" in str(err)


def test_frame_not_found_lists_frames() -> None:
    err = ck.FrameNotFound("tcp", ["universe", "tool"])
    assert "tool" in str(err) and err.available == ("universe", "tool")
    assert str(err).startswith("frame 'tcp' not in the model") and err.argument == "frame"
    with pytest.raises(ck.FrameNotFound, match=r"^tool_frame: frame 'tcp' not in the model"):
        ck.Arm.from_model(ck.CucumberArm().model, "tcp")


def test_can_errors_carry_the_stream_report() -> None:
    times = np.arange(4, dtype=np.float64) * 0.01
    stop = canbus.StopReason(canbus.StopKind.BUS_ERROR, detail="off")
    report = canbus.StreamReport(10, 4, False, 0.01, times, stop)
    typed: StreamReportLike = report  # mypy checks StreamReport against the Protocol
    err = ck.BusError("bus off", typed)
    assert err.report is report and "after 4 complete set-point frames" in str(err)
    assert ck.JointFault("elbow", 2, report).report is report
    silent = ck.JointsSilent(["waist", "wrist"], 0.5, report)
    assert silent.joints == ("waist", "wrist") and silent.report is report
    assert "waist, wrist" in str(silent) and "0.5 s" in str(silent)


def test_junk_data_gives_usable_messages_and_typed_attributes() -> None:
    err = ck.IKNotConverged("far", None)  # type: ignore[arg-type]
    assert math.isnan(err.residual) and err.iterations == -1
    assert "'far'" in str(err) and "None iterations" in str(err)
    target = ck.UnreachableTarget(5, "r", limit="x")  # type: ignore[arg-type]  # limit
    assert target.target == (5.0,) and target.limit is None
    assert ck.UnreachableTarget("xyz", "r").target == ()
    assert "'xyz'" in str(ck.UnreachableTarget("xyz", "r"))
    silent = ck.JointsSilent("waist", "soon")  # type: ignore[arg-type]
    assert silent.joints == ("waist",) and math.isnan(silent.timeout) and "'soon'" in str(silent)
    assert ck.JointFault("elbow", 1.5).code == -1  # type: ignore[arg-type]
    assert str(ck.BusError(3, report=object())) == "CAN bus error: 3"  # type: ignore[arg-type]
    assert "<int of 1101 bits>" in str(ck.JointLimitError("j", 2**1100, 0, 1))
    assert "unprintable" in str(ck.FrameEncodeError("s", _BrokenRepr(), 0, 1))  # type: ignore[arg-type]


def _parameters(cls: type[BaseException]) -> int:
    code = cls.__init__.__code__
    return int(code.co_argcount) - 1


@pytest.mark.parametrize("cls", EXCEPTIONS, ids=lambda cls: cls.__name__)
@given(st.lists(JUNK, min_size=6, max_size=6))
def test_every_constructor_takes_junk(cls: type[BaseException], junk: list[Any]) -> None:
    count = 1 if cls is ck.CukekinError else _parameters(cls)
    err = cls(*junk[:count])
    text = str(err)
    assert isinstance(text, str) and (text or cls is ck.CukekinError)
    for name in ("residual", "value", "lower", "upper", "timeout", "minimum", "maximum"):
        if hasattr(err, name):
            assert isinstance(getattr(err, name), float), name
    for name in ("iterations", "code"):
        if hasattr(err, name):
            assert isinstance(getattr(err, name), int), name
    for name in ("argument", "expected", "got", "joint", "reason", "frame", "signal"):
        value = getattr(err, name, "")
        assert value is None or isinstance(value, str), name
    for name in ("target", "joints", "available"):
        if hasattr(err, name):
            assert isinstance(getattr(err, name), tuple), name


@pytest.mark.parametrize("cls", EXCEPTIONS, ids=lambda cls: cls.__name__)
def test_every_error_pickles_with_its_message_and_data(cls: type[BaseException]) -> None:
    count = 1 if cls is ck.CukekinError else _parameters(cls)
    err = cls(*["q", "x", "y", 1.0, 0.0, 2.0][:count])
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is cls and str(back) == str(err)
    assert back.__dict__.keys() == err.__dict__.keys()


def _fails_in_a_worker(_: int) -> None:
    ck.CucumberArm().fk([1.0, 2.0])


def test_an_error_in_a_spawned_worker_reaches_the_parent() -> None:
    context = multiprocessing.get_context("spawn")
    with context.Pool(1) as pool, pytest.raises(ck.ShapeError) as info:
        pool.map(_fails_in_a_worker, [0], chunksize=1)
    assert str(info.value).startswith("q")
