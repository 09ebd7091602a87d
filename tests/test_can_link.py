"""The streamer, the simulated joints and the monitor's cycle, over python-can's virtual bus."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from typing import Any

import can
import numpy as np
import pytest

import cukekin as ck
from cukekin import canbus

START = np.radians([0.0, 45.0, -60.0, 15.0])
MODELS = [canbus.ServoModel(lag=0.03, dead_band=math.radians(p)) for p in (0.2, 0.5, 0.8, 0.3)]
TARGETS = [[0.70, 0.20, 0.67], [0.55, -0.25, 0.80], [0.75, -0.15, 0.45]]


@pytest.fixture
def joints(channel: str) -> Iterator[list[canbus.SimulatedJoint]]:
    nodes = canbus.start_simulated_joints(START, MODELS, channel=channel)
    yield nodes
    for node in nodes:
        node.stop()


class FakeClock:
    """A clock that sleep() advances, with a late wake-up every few calls."""

    def __init__(self, late: float) -> None:
        self.now = 0.0
        self.calls = 0
        self.late = late

    def clock(self) -> float:
        self.now += 1e-6  # each read costs a microsecond, so spins end
        return self.now

    def sleep(self, seconds: float) -> None:
        self.calls += 1
        self.now += seconds + (self.late if self.calls % 3 == 0 else 0.0)


def test_absolute_deadlines_do_not_drift(open_bus: Callable[[], Any]) -> None:
    bus = open_bus()
    fake = FakeClock(late=0.004)
    streamer = canbus.SetpointStreamer(bus, period=0.01, clock=fake.clock, sleep=fake.sleep)
    report = streamer.stream(np.zeros((100, 4)))
    assert report.completed and report.frames_sent == 100
    # every third wake-up is 4 ms late, yet no lateness carries over to the next frame
    assert report.max_deviation < 0.0045
    assert report.deviation[-1] < 0.0045
    assert abs(report.mean_period - 0.01) < 1e-4


def test_frames_on_the_bus_decode_with_the_dbc(open_bus: Callable[[], Any]) -> None:
    sender = open_bus()
    capture = open_bus()
    q = np.radians(np.linspace([0, 10, -20, 10], [15.95, 55.82, -33.48, -22.34], 7))
    fake = FakeClock(late=0.0)
    streamer = canbus.SetpointStreamer(  # seven coarse steps: the codec, not the limits
        sender, period=0.01, clock=fake.clock, sleep=fake.sleep, vmax=1e3, amax=1e6
    )
    report = streamer.stream(q)
    frames = [capture.recv(timeout=1.0) for _ in range(7)]
    assert report.completed and report.frames_skipped == 0
    db: Any = canbus.Codec().db
    counters = []
    for frame, row in zip(frames, q, strict=True):
        assert frame is not None and frame.arbitration_id == 0x021 and not frame.is_extended_id
        decoded = db.decode_message(frame.arbitration_id, frame.data)
        np.testing.assert_allclose(
            [decoded[f"theta{k + 1}"] for k in range(4)], np.degrees(row), atol=0.005 + 1e-9
        )
        counters.append(decoded["counter"])
    assert counters == list(range(7))


def test_nothing_is_sent_when_a_setpoint_is_bad(open_bus: Callable[[], Any]) -> None:
    sender = open_bus()
    capture = open_bus()
    q = np.zeros((20, 4))
    q[19, 2] = math.nan
    with pytest.raises(ck.FrameEncodeError):
        canbus.SetpointStreamer(sender, period=0.001).stream(q)
    assert capture.recv(timeout=0.05) is None


class FailingBus(can.BusABC):
    """A bus whose send fails after a number of frames."""

    def __init__(self, channel: str, fail_after: int) -> None:
        super().__init__(channel=channel)
        self.inner = can.Bus(interface="virtual", channel=channel)
        self.sent = 0
        self.fail_after = fail_after

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        if self.sent >= self.fail_after:
            raise can.CanOperationError("transmit buffer full (bus off?)")
        self.inner.send(msg, timeout)
        self.sent += 1

    def _recv_internal(self, timeout: float | None) -> tuple[Any, bool]:
        return self.inner.recv(timeout), False

    def shutdown(self) -> None:
        self.inner.shutdown()
        super().shutdown()


def test_bus_error_mid_stream_stops_and_reports(channel: str, open_bus: Callable[[], Any]) -> None:
    bus = FailingBus(channel, fail_after=12)
    capture = open_bus()
    fake = FakeClock(late=0.0)
    streamer = canbus.SetpointStreamer(bus, period=0.01, clock=fake.clock, sleep=fake.sleep)
    with pytest.raises(ck.BusError) as info:
        streamer.stream(np.zeros((50, 4)))
    report = info.value.report
    assert isinstance(report, canbus.StreamReport)
    assert report.frames_sent == 12 and not report.completed
    assert "bus off" in str(info.value)
    frames = []
    while (frame := capture.recv(timeout=0.05)) is not None:
        frames.append(frame)
    assert len(frames) == 12 and all(len(f.data) == 8 for f in frames)  # whole sets only
    bus.shutdown()


def test_stop_is_clean(open_bus: Callable[[], Any]) -> None:
    bus = open_bus()
    fake = FakeClock(late=0.0)
    streamer = canbus.SetpointStreamer(bus, period=0.01, clock=fake.clock, sleep=fake.sleep)
    report = streamer.stream(
        np.zeros((40, 4)), on_frame=lambda k: streamer.stop() if k == 9 else None
    )
    assert report.frames_sent == 10 and not report.completed
    assert report.stop_reason == canbus.StopReason(canbus.StopKind.STOPPED)


def test_the_whole_cycle(open_bus: Callable[[], Any], joints: list[canbus.SimulatedJoint]) -> None:
    bus = open_bus()
    arm = ck.CucumberArm()
    with canbus.UpperMonitor(bus, arm, vmax=1.0, amax=4.0, settle=0.3, watchdog=0.5) as monitor:
        np.testing.assert_allclose(monitor.report_angles(), START, atol=math.radians(0.005))
        results = monitor.run(TARGETS)
        stats = monitor.stats
    assert len(results) == 3
    precision = np.array([m.dead_band for m in MODELS])
    for result, target in zip(results, TARGETS, strict=True):
        np.testing.assert_allclose(arm.tool_position(result.q_command), target, atol=1e-12)
        assert result.stream.completed
        # each joint settles within its configured precision (+ the 0.01 deg encoding step)
        assert (np.abs(result.joint_error) <= precision + math.radians(0.011)).all()
        np.testing.assert_array_equal(result.trajectory.q[-1], result.q_command)
    assert stats.malformed_frames == 0 and stats.unknown_frames == 0
    for node in joints:
        assert node.stats.setpoints == sum(r.stream.frames_sent for r in results)
        assert node.stats.counter_gaps == 0


def test_silent_joint_is_named(channel: str, open_bus: Callable[[], Any]) -> None:
    models = [
        canbus.ServoModel(),
        canbus.ServoModel(silent=True),
        canbus.ServoModel(),
        canbus.ServoModel(silent=True),
    ]
    nodes = canbus.start_simulated_joints(START, models, channel=channel)
    bus = open_bus()
    try:
        with (
            canbus.UpperMonitor(bus, report_timeout=0.2) as monitor,
            pytest.raises(ck.JointsSilent) as info,
        ):
            monitor.run(TARGETS)
        assert info.value.joints == ("shoulder", "wrist")
    finally:
        bus.shutdown()
        for node in nodes:
            node.stop()


def test_corrupted_and_unexpected_frames_are_counted_not_fatal(
    open_bus: Callable[[], Any], joints: list[canbus.SimulatedJoint]
) -> None:
    bus = open_bus()
    noise = open_bus()
    with canbus.UpperMonitor(bus, vmax=1.0, amax=4.0, watchdog=0.5) as monitor:
        noise.send(can.Message(arbitration_id=0x021, data=b"\x01\x02", is_extended_id=False))
        noise.send(can.Message(arbitration_id=0x7FF, data=b"\x00" * 8, is_extended_id=False))
        noise.send(can.Message(arbitration_id=0x022, data=b"\x00", is_extended_id=False))
        noise.send(can.Message(arbitration_id=0x12345, data=b"\x00", is_extended_id=True))
        result = monitor.move(TARGETS[0], monitor.report_angles())
        assert result.stream.completed
        assert monitor.stats.malformed_frames == 1  # the 1-byte WAIST_STATUS
        assert monitor.stats.unknown_frames == 2  # 0x7FF and the extended frame
    for node in joints:
        assert node.stats.malformed_frames == 1  # the 2-byte SETPOINT
        assert node.stats.unknown_frames == 2


def test_fault_and_mid_stream_silence_stop_the_stream(channel: str) -> None:
    for model, error in (
        (canbus.ServoModel(fault_after=0.3), ck.JointFault),
        (canbus.ServoModel(silent_after=0.3), ck.JointsSilent),
    ):
        name = f"{channel}-{error.__name__}"
        nodes = canbus.start_simulated_joints(
            START,
            [canbus.ServoModel(), canbus.ServoModel(), model, canbus.ServoModel()],
            channel=name,
        )
        bus = can.Bus(interface="virtual", channel=name)
        try:
            with canbus.UpperMonitor(bus, vmax=0.5, amax=1.0, watchdog=0.5) as monitor:
                q = monitor.report_angles()
                with pytest.raises(error) as info:
                    monitor.move(TARGETS[0], q)
            report = info.value.report  # type: ignore[attr-defined]
            assert not report.completed and 20 < report.frames_sent < report.frames_planned
            assert "elbow" in str(info.value)
        finally:
            bus.shutdown()
            for node in nodes:
                node.stop()


@pytest.mark.skipif(
    not canbus.vcan_available(),
    reason="no vcan0 SocketCAN interface here "
    "(`ip link add dev vcan0 type vcan && ip link set up vcan0` to create one)",
)
def test_the_cycle_on_vcan0() -> None:  # pragma: no cover - needs a vcan0 interface
    nodes = canbus.start_simulated_joints(START, MODELS, interface="socketcan", channel="vcan0")
    bus = canbus.open_bus("socketcan", "vcan0")
    try:
        with canbus.UpperMonitor(bus, vmax=1.0, amax=4.0, watchdog=0.5) as monitor:
            results = monitor.run(TARGETS[:1])
        assert results[0].stream.completed
    finally:
        bus.shutdown()
        for node in nodes:
            node.stop()


def test_targets_from_csv(tmp_path: Any) -> None:
    path = tmp_path / "targets.csv"
    path.write_text("x,y,z\n700,200,670\n# comment\n550,-250,800\n")
    targets = list(canbus.targets_from_csv(path))
    np.testing.assert_allclose(targets, [[0.7, 0.2, 0.67], [0.55, -0.25, 0.8]])
    with pytest.raises(ck.InvalidArgumentError, match="units"):
        list(canbus.targets_from_csv(path, units="inch"))


def test_out_of_order_and_repeated_frames_are_counted(
    open_bus: Callable[[], Any], joints: list[canbus.SimulatedJoint]
) -> None:
    sender = open_bus()
    codec = canbus.Codec()
    for counter in (0, 1, 3, 2, 2, 3):  # a reorder and a repeat
        data = codec.encode_setpoint(START, counter)
        sender.send(can.Message(arbitration_id=0x021, data=data, is_extended_id=False))
    deadline = 2.0
    start = time.perf_counter()
    while any(j.stats.setpoints < 6 for j in joints) and time.perf_counter() - start < deadline:
        time.sleep(0.01)
    for node in joints:
        assert node.stats.setpoints == 6
        assert node.stats.counter_gaps == 3  # 1->3 (lost), 3->2 (reordered), 2->2 (repeated)


def test_a_bus_that_raises_on_send_is_reported(channel: str) -> None:
    bus = FailingBus(channel, fail_after=0)
    with canbus.UpperMonitor(bus, report_timeout=0.2) as monitor, pytest.raises(ck.BusError):
        monitor.report_angles()
    bus.shutdown()


def test_no_joints_at_all_times_out(open_bus: Callable[[], Any]) -> None:
    bus = open_bus()
    with (
        canbus.UpperMonitor(bus, report_timeout=0.1) as monitor,
        pytest.raises(ck.JointsSilent) as info,
    ):
        monitor.report_angles()
    assert info.value.joints == canbus.JOINTS


def test_monitor_validates_its_limits(open_bus: Callable[[], Any]) -> None:
    bus = open_bus()
    with pytest.raises(ck.InvalidArgumentError, match="vmax"):
        canbus.UpperMonitor(bus, vmax=0.0)


def test_targets_from_a_huge_sparse_file_are_refused_at_the_first_long_line(tmp_path: Any) -> None:
    # Before: a 3 GB sparse file was read as one line, then a raw MemoryError (3.3 GB, 20 s).
    import os
    import subprocess
    import sys

    path = tmp_path / "sparse.csv"
    with path.open("wb") as file:
        file.truncate(3 * 1024**3)
    script = (
        "import resource; resource.setrlimit(resource.RLIMIT_AS, (1_500_000_000,) * 2)\n"
        "from cukekin import canbus\n"
        "try:\n"
        f"    next(iter(canbus.targets_from_csv({str(path)!r})))\n"
        "except Exception as exc:\n"
        "    print(type(exc).__name__, exc)\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=60, cwd=os.getcwd()
    )
    assert result.stdout.startswith("InvalidArgumentError path:"), result.stdout + result.stderr
    assert "4096 characters" in result.stdout
