"""Every public callable of ``cukekin.canbus`` against junk, one argument at a time.

Each call either gives a sane result or raises a :class:`cukekin.CukekinError`
that names the argument; never a foreign exception (TypeError, OverflowError,
cantools' errors, numpy's), never a non-finite number in a result. Whatever a
call starts (threads, bus connections) is stopped again.
"""

from __future__ import annotations

import math
import os
import tempfile
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import can
import numpy as np
import pytest

import cukekin as ck
from cukekin import canbus
from tests.can_fakes import FakeClock

JUNK: list[Any] = [
    None,
    "1",
    "",
    b"\x00",
    [],
    [[1.0, 2.0]],
    [1.0, "a"],
    {},
    object(),
    math.nan,
    math.inf,
    -math.inf,
    -1,
    0,
    1,
    0.5,
    1e300,
    -1e300,
    1e-300,
    5e-324,
    2**1100,
    -(2**1100),
    True,
    1 + 1j,
    np.float32(0.5),
    np.float64(math.nan),
    np.int64(3),
    np.uint8(7),
    np.bool_(False),
    np.array(0.25),
    np.array([1.0, 2.0]),
    np.zeros((2, 2, 4)),
    np.array(["a", "b"]),
    np.zeros(4, dtype=">f8"),
    # widened (issue 24): 0-d arrays as options, zero-size, ragged, objects, sizes, memmaps
    np.array("virtual"),
    np.array(None, dtype=object),
    np.array(True),
    np.zeros(0),
    np.zeros((0, 4)),
    np.array([], dtype=object),
    [[0.1, 0.2], [0.3]],
    np.array([0.1, None, 0.3, 0.4], dtype=object),
    np.array([2**70, 0, 0, 0], dtype=object),
    np.array([1j, 0.0, 0.0, 0.0]),
    np.array([True, False, True, False]),
    2**40,
    -(2**31),
    2**63,
    "nan",
]


def _unaligned(shape: tuple[int, ...], offset: int) -> np.ndarray:
    """Contiguous float64 zeros at byte ``offset``: a memmap (4) or a bytearray's view (1)."""
    count = math.prod(shape)
    if offset == 1:
        return np.ndarray(shape, np.float64, bytearray(8 * count + 1), offset=1)
    handle, path = tempfile.mkstemp(suffix=".bin")
    os.write(handle, b"\0" * (offset + 8 * count))
    os.close(handle)
    array = np.memmap(path, dtype=np.float64, mode="r", offset=offset, shape=shape)
    os.unlink(path)  # the mapping stays
    return array


JUNK += [_unaligned((4,), 1), _unaligned((3, 4), 4)]

ARM = ck.CucumberArm(vmax=5.0, amax=40.0)
CODEC = canbus.Codec()
STATUS = CODEC.encode_status(0, 0.1)
SETPOINT = CODEC.encode_setpoint(np.zeros(4), 0)


class NullBus(can.BusABC):
    """A bus that accepts every frame and never receives one."""

    def __init__(self, channel: str = "null") -> None:
        super().__init__(channel=channel)

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        pass

    def _recv_internal(self, timeout: float | None) -> tuple[Any, bool]:
        return None, False


NULL = NullBus()


@pytest.fixture(scope="module", autouse=True)
def _shut_null_bus() -> Iterator[None]:
    yield
    NULL.shutdown()


def dispose(result: Any) -> None:
    """Stop what a call started: nodes, buses, monitors, lists of them."""
    if isinstance(result, (list, tuple)):
        for item in result:
            dispose(item)
    elif isinstance(result, canbus.SimulatedJoint):
        result.stop()
    elif isinstance(result, canbus.UpperMonitor):
        result.close()
    elif isinstance(result, can.BusABC):
        result.shutdown()


def sane(result: Any) -> None:
    """No non-finite number hides in a result."""
    if isinstance(result, float):
        assert math.isfinite(result), result
    elif isinstance(result, np.ndarray) and result.dtype.kind == "f":
        assert np.isfinite(result).all()
    elif isinstance(result, (list, tuple)):
        for item in result:
            sane(item)


@dataclass
class Spec:
    """A callable, valid keyword arguments, and the words its errors may use per argument."""

    label: str
    call: Callable[..., Any]
    valid: dict[str, Any]
    words: dict[str, tuple[str, ...]] = field(default_factory=dict)
    consume: bool = False  # the result is an iterator to read to the end
    allowed: tuple[type[Exception], ...] = ()  # outcomes as correct as a result


def _csv() -> Path:
    path = Path(tempfile.gettempdir()) / f"cukekin-fuzz-{uuid.uuid4().hex}.csv"  # not the tree
    path.write_text("x,y,z\n700,200,670\n")
    return path


CSV = _csv()


@pytest.fixture(scope="module", autouse=True)
def _remove_csv() -> Iterator[None]:
    yield
    CSV.unlink(missing_ok=True)


def streamer(**kwargs: Any) -> canbus.SetpointStreamer:
    fake = FakeClock()
    return canbus.SetpointStreamer(NULL, clock=fake.clock, sleep=fake.sleep, **kwargs)


def specs(channel: str) -> list[Spec]:
    status = {
        "joint": 0,
        "angle": 0.1,
        "setpoint_counter": 1,
        "ready": True,
        "fault": False,
        "counter": 2,
        "fault_code": 0,
    }
    report: dict[str, Any] = {
        "frames_planned": 3,
        "frames_sent": 2,
        "completed": False,
        "period": 0.01,
        "send_times": [0.0, 0.01],
        "stop_reason": None,
        "frames_skipped": 0,
        "sent_index": None,
    }
    servo = {
        "lag": 0.05,
        "precision": 0.5,
        "noise": 0.0,
        "fault_after": None,
        "silent": False,
        "silent_after": None,
    }
    monitor = {
        "period": 0.01,
        "vmax": None,
        "amax": None,
        "pitch": 0.0,
        "report_timeout": 0.05,
        "settle": 0.0,
        "watchdog": 0.1,
    }
    q: dict[str, tuple[str, ...]] = {"q": ("q", "theta")}
    plan = ck.cycloidal(np.zeros(4), np.full(4, 0.1), 0.02, np.linspace(0.0, 0.02, 3))
    cycle = {
        "target": np.array([0.7, 0.2, 0.67]),
        "q_start": np.zeros(4),
        "q_command": np.full(4, 0.1),
        "q_reached": np.full(4, 0.1),
        "trajectory": plan,
        "stream": canbus.StreamReport(**report),
        "reported": np.zeros((2, 4)),
        "reason": None,
    }
    return [
        Spec("Codec", canbus.Codec, {"dbc": None}),
        Spec("Codec.setpoint_counts", CODEC.setpoint_counts, {"q": np.zeros(4)}, q),
        Spec("Codec.encode_setpoint", CODEC.encode_setpoint, {"q": np.zeros(4), "counter": 0}, q),
        Spec(
            "Codec.encode_trajectory",
            CODEC.encode_trajectory,
            {"q": np.zeros((2, 4)), "first_counter": 0},
            q,
        ),
        Spec("Codec.pack_setpoint", CODEC.pack_setpoint, {"counts": [0, 0, 0, 0], "counter": 0}),
        Spec("Codec.decode_setpoint", CODEC.decode_setpoint, {"data": SETPOINT}),
        Spec("Codec.encode_status", CODEC.encode_status, status),
        Spec("Codec.decode_status", CODEC.decode_status, {"frame_id": 0x022, "data": STATUS}),
        Spec("Codec.encode_request", CODEC.encode_request, {"request": 0}),
        Spec("Codec.follows", CODEC.follows, {"last": 1, "counter": 2}),
        Spec("Codec.status_encodable", CODEC.status_encodable, {"angle": 0.0}),
        Spec("Codec.clamp_status_angle", CODEC.clamp_status_angle, {"angle": 0.0}),
        Spec("JointStatus", canbus.JointStatus, status),
        Spec("frame_bits", canbus.frame_bits, {"dlc": 8, "worst_case_stuffing": True}),
        Spec(
            "bus_load",
            canbus.bus_load,
            {"frames_per_period": {8: 1, 5: 4}, "period": 0.01, "bitrate": 1e6},
        ),
        Spec(
            "StopReason",
            canbus.StopReason,
            {"kind": canbus.StopKind.FAULT, "joints": ("waist",), "code": 1, "detail": ""},
        ),
        Spec("StreamReport", canbus.StreamReport, report),
        Spec("FrameStats", canbus.FrameStats, {"unknown_frames": 0, "counter_gaps": 0}),
        Spec("BusStats", canbus.BusStats, {"statuses": 1, "duplicate_frames": 0}),
        Spec("NodeStats", canbus.NodeStats, {"setpoints": 1, "requests": 0}),
        Spec("ServoModel", canbus.ServoModel, servo),
        Spec(
            "SimulatedJoint",
            canbus.SimulatedJoint,
            {
                "joint": 1,
                "start_angle": 0.2,
                "model": None,
                "interface": "virtual",
                "channel": channel,
                "seed": 0,
            },
            {"interface": ("interface",), "channel": ("channel", "bus")},
        ),
        Spec(
            "start_simulated_joints",
            canbus.start_simulated_joints,
            {
                "start": (0.0, 0.5, -0.5, 0.0),
                "models": None,
                "interface": "virtual",
                "channel": channel,
                "seed": 0,
            },
            {"start": ("start",)},
        ),
        Spec(
            "SetpointStreamer",
            canbus.SetpointStreamer,
            {
                "bus": NULL,
                "codec": None,
                "period": 0.01,
                "spin": 0.0,
                "arm": None,
                "clock": FakeClock().clock,
                "sleep": None,
            },
        ),
        Spec(
            "SetpointStreamer.stream",
            streamer().stream,
            {"q": np.zeros((3, 4)), "should_stop": None, "on_frame": None},
            {"q": ("q", "theta", "waist", "shoulder", "elbow", "wrist")},
        ),
        Spec(
            "UpperMonitor",
            canbus.UpperMonitor,
            {"bus": NULL, "arm": None, **monitor},
        ),
        Spec(
            "targets_from_csv",
            canbus.targets_from_csv,
            {"path": CSV, "units": "mm"},
            consume=True,
        ),
        Spec(
            "open_bus",
            canbus.open_bus,
            {"interface": "virtual", "channel": channel},
            {"interface": ("interface",), "channel": ("channel", "bus")},
        ),
        Spec(
            "open_bus(**kwargs)",
            lambda **kw: canbus.open_bus("virtual", channel, **kw),
            {"receive_own_messages": False},
        ),
        Spec("vcan_available", canbus.vcan_available, {"name": "vcan0"}),
        Spec("CycleResult", canbus.CycleResult, cycle),
        Spec("DuplicateNode", canbus.DuplicateNode, {"joints": ("waist",), "report": None}),
        Spec(
            "SetpointLimitError",
            canbus.SetpointLimitError,
            {"joint": "waist", "value": 2.0, "lower": -1.0, "upper": 1.0, "sample": 3},
        ),
        Spec(
            "SetpointStepError",
            canbus.SetpointStepError,
            {
                "argument": "q",
                "joint": "waist",
                "sample": 3,
                "quantity": "velocity",
                "value": 2.0,
                "limit": 1.0,
            },
        ),
    ]


def _cases() -> list[tuple[str, str]]:
    return [(s.label, name) for s in specs("x") for name in s.valid]


def attempt(spec: Spec, name: str, value: Any) -> None:
    kwargs = {**spec.valid, name: value}
    words = spec.words.get(name, (name,))
    try:
        result = spec.call(**kwargs)
        if spec.consume:
            result = list(result)
    except spec.allowed:
        return
    except ck.CukekinError as error:
        text = f"{getattr(error, 'argument', '')} {error}"
        assert any(w in text for w in words), f"{spec.label}({name}={value!r}): {text!r}"
        return
    except Exception as error:  # pragma: no cover - what this file exists to catch
        pytest.fail(f"{spec.label}({name}={value!r}) leaked {type(error).__name__}: {error}")
    try:
        sane(result)
    finally:
        dispose(result)


@pytest.mark.parametrize(("label", "name"), _cases())
def test_one_argument_at_a_time(label: str, name: str) -> None:
    channel = f"fuzz-{uuid.uuid4().hex}"
    spec = next(s for s in specs(channel) if s.label == label)
    attempt(spec, name, spec.valid[name])  # the valid call itself works
    for value in JUNK:
        attempt(spec, name, value)


# An enum: StopKind("junk") raising ValueError is Python's Enum protocol, not a leak.
NOT_DRIVEN = {"StopKind"}


def test_every_public_callable_of_canbus_is_driven() -> None:
    driven = {s.label.split(".")[0].split("(")[0] for s in specs("x")}
    public = {n for n in canbus.__all__ if callable(getattr(canbus, n))}
    assert public - NOT_DRIVEN <= driven, sorted(public - NOT_DRIVEN - driven)
    assert public >= NOT_DRIVEN


@pytest.fixture(scope="module")
def live() -> Iterator[tuple[canbus.UpperMonitor, list[canbus.SimulatedJoint]]]:
    channel = f"fuzz-{uuid.uuid4().hex}"
    nodes = canbus.start_simulated_joints((0.0, 0.5, -0.5, 0.0), channel=channel)
    bus = canbus.open_bus("virtual", channel)
    monitor = canbus.UpperMonitor(bus, ARM, settle=0.0, watchdog=0.5)
    yield monitor, nodes
    monitor.close()
    bus.shutdown()
    dispose(nodes)


@pytest.mark.parametrize(
    ("method", "valid"),
    [
        ("report_angles", {"timeout": 0.5}),
        ("check_start", {"q_start": (0.0, 0.5, -0.5, 0.0)}),
        ("move", {"target": [0.7, 0.2, 0.67], "q_start": None, "on_frame": None}),
        ("run", {"targets": [], "on_frame": None}),
    ],
)
def test_monitor_methods(
    live: tuple[canbus.UpperMonitor, list[canbus.SimulatedJoint]],
    method: str,
    valid: dict[str, Any],
) -> None:
    monitor, _ = live
    if "q_start" in valid and valid["q_start"] is None:
        valid = {**valid, "q_start": monitor.report_angles()}
    words = {"targets": ("targets", "target"), "target": ("target",)}
    spec = Spec(f"UpperMonitor.{method}", getattr(monitor, method), valid, words)
    # an accepted target or start may be unreachable from here: a correct answer too
    spec.allowed = (ck.UnreachableTarget, ck.JointLimitError)
    if method == "report_angles":
        spec.allowed = (ck.JointsSilent,)  # a tiny timeout is valid: nobody answers that fast
    for name in valid:
        # on move, each accepted on_frame streams a whole move: a few values only
        values = [None, 1, "f", object()] if method == "move" and name == "on_frame" else JUNK
        for value in values:
            attempt(spec, name, value)
