"""The streamer's safety contract: limits at the last step, stops never lost, no bursts."""

from __future__ import annotations

import math
import threading
import time
from typing import Any

import can
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cukekin as ck
from cukekin import canbus
from tests.can_fakes import FakeClock, StallingBus

ARM = ck.CucumberArm()


def drain(bus: can.BusABC) -> list[can.Message]:
    frames = []
    while (frame := bus.recv(timeout=0.05)) is not None:
        frames.append(frame)
    return frames


class RaisingBus(can.BusABC):
    """A driver that raises a non-CAN exception after some frames."""

    def __init__(self, channel: str, after: int, error: Exception) -> None:
        super().__init__(channel=channel)
        self.after, self.error, self.sent = after, error, 0

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        if self.sent >= self.after:
            raise self.error
        self.sent += 1

    def _recv_internal(self, timeout: float | None) -> tuple[Any, bool]:
        return None, False


class NullBus(can.BusABC):
    def __init__(self, channel: str) -> None:
        super().__init__(channel=channel)

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        pass

    def _recv_internal(self, timeout: float | None) -> tuple[Any, bool]:
        return None, False


# -- limits -----------------------------------------------------------------------


def test_a_setpoint_outside_the_limits_is_refused_and_nothing_sent(
    bus: can.BusABC, capture: can.BusABC
) -> None:
    q = np.zeros((30, 4))
    q[:, 1] = 0.3
    q[17, 0] = 2.0  # encodable (+-163 deg), but the waist stops at 90 deg
    with pytest.raises(canbus.SetpointLimitError) as info:
        canbus.SetpointStreamer(bus, period=0.001).stream(q)
    error = info.value
    assert isinstance(error, ck.JointLimitError)
    assert (error.joint, error.value, error.sample) == ("waist", 2.0, 17)
    assert (error.lower, error.upper) == (-math.pi / 2, math.pi / 2)
    assert "waist" in str(error) and "set-point 17" in str(error)
    assert drain(capture) == []


def test_the_limits_are_the_given_arms(bus: can.BusABC) -> None:
    narrow = ck.CucumberArm(upper=np.radians([30.0, 90.0, 0.0, 90.0]).tolist())
    q = np.tile(np.radians([45.0, 10.0, -10.0, 0.0]), (3, 1))
    canbus.SetpointStreamer(bus, period=0.001).stream(q)  # within the paper's limits
    with pytest.raises(canbus.SetpointLimitError, match="waist"):
        canbus.SetpointStreamer(bus, period=0.001, arm=narrow).stream(q)


ODD = ck.CucumberArm(lower=[-1.0, 0.001, -1.234567, -0.5], upper=[1.0, 1.3, -0.0001, 0.7])


@settings(max_examples=60, deadline=None)
@given(
    hnp.arrays(np.float64, (5, 4), elements=st.floats(0, 1)),
    st.lists(st.sampled_from([0, 1]), min_size=4, max_size=4),
)
def test_every_frame_decodes_within_the_limits(fraction: np.ndarray, edge: list[int]) -> None:
    """Limits that are not multiples of the 0.01 deg step: the wire value rounds inward."""
    q = ODD.lower + fraction * (ODD.upper - ODD.lower)
    q[0] = np.where(edge, ODD.upper, ODD.lower)  # exactly on a limit
    bus = NullBus("null")
    try:
        counts = canbus.SetpointStreamer(bus, arm=ODD).setpoint_counts(q)
    finally:
        bus.shutdown()
    scale = canbus.Codec().angle_scale
    decoded = np.radians(counts * scale)
    assert (decoded >= ODD.lower).all() and (decoded <= ODD.upper).all()
    assert np.abs(decoded - q).max() <= math.radians(0.01) * (1 + 1e-9)  # one step at most


# -- stop -------------------------------------------------------------------------


def test_a_stop_from_another_thread_ends_a_long_stream_within_a_period(bus: can.BusABC) -> None:
    streamer = canbus.SetpointStreamer(bus, period=0.01)
    q = np.tile(np.radians([0.0, 30.0, -30.0, 0.0]), (20_000, 1))
    asked: list[float] = []

    def stop() -> None:
        asked.append(time.perf_counter())
        streamer.stop()

    timer = threading.Timer(0.05, stop)
    timer.start()
    report = streamer.stream(q)
    ended = time.perf_counter()
    timer.join()
    assert report.stop_reason == canbus.StopReason(canbus.StopKind.STOPPED)
    assert not report.completed and report.frames_sent < 100
    assert ended - asked[0] < 0.01 + 0.05  # one period, and slack for a loaded host


def test_a_stop_asked_while_encoding_is_not_lost(bus: can.BusABC) -> None:
    fake = FakeClock()
    streamer = canbus.SetpointStreamer(bus, period=0.01, clock=fake.clock, sleep=fake.sleep)
    calls = 0

    def should_stop() -> None:
        nonlocal calls
        calls += 1

    streamer.stop()  # before stream(): it latches, so the next stream acts on it at once
    held = streamer.stream(np.zeros((3, 4)), should_stop=should_stop)
    assert held.frames_sent == 0 and held.stop_reason is not None
    assert held.stop_reason.kind is canbus.StopKind.STOPPED
    first = streamer.stream(np.zeros((3, 4)), should_stop=should_stop)  # acted on: cleared
    assert first.completed and first.frames_sent == 3
    # stop() inside the stream's check before the first frame: nothing is sent
    report = streamer.stream(
        np.zeros((50, 4)), should_stop=lambda: streamer.stop(), on_frame=lambda k: None
    )
    assert report.frames_sent == 0 and report.stop_reason is not None
    assert report.stop_reason.kind is canbus.StopKind.STOPPED


# -- a stalled bus ------------------------------------------------------------------


def test_a_stalled_bus_delays_the_stream_instead_of_skipping_or_bursting(channel: str) -> None:
    # Skipping to the set-point due now once stepped 9x vmax after a stall: every frame goes
    # out in order instead, one period apart, and the report counts the delay.
    fake = FakeClock()
    bus = StallingBus(channel, fake, at=10, stall=1.0)
    streamer = canbus.SetpointStreamer(bus, period=0.01, clock=fake.clock, sleep=fake.sleep)
    q = np.tile(np.radians([0.0, 30.0, -30.0, 0.0]), (300, 1))
    q[:, 0] = np.linspace(0.0, 1.0, 300)
    report = streamer.stream(q)
    bus.shutdown()
    gaps = np.diff(bus.sent_at)
    assert gaps.min() > 0.009  # never two frames closer than a period: no burst
    assert report.completed and report.frames_skipped == 0 and report.frames_sent == 300
    np.testing.assert_array_equal(report.sent_index, np.arange(300))
    assert report.delay == pytest.approx(1.0, abs=0.02)
    sent = q[report.sent_index]
    assert np.abs(np.diff(sent, axis=0)).max() <= 0.5 * 0.01  # within vmax, stall or not


def test_the_last_setpoint_is_sent_after_a_stall_past_the_end(channel: str) -> None:
    fake = FakeClock()
    bus = StallingBus(channel, fake, at=3, stall=5.0)
    streamer = canbus.SetpointStreamer(bus, period=0.01, clock=fake.clock, sleep=fake.sleep)
    report = streamer.stream(np.zeros((50, 4)))
    bus.shutdown()
    assert report.completed and list(report.sent_index) == list(range(50))
    assert report.frames_skipped == 0 and report.delay == pytest.approx(5.0, abs=0.02)


@pytest.mark.parametrize(
    "error", [OSError(105, "No buffer space"), RuntimeError("driver gone"), ValueError("bad")]
)
def test_a_failing_driver_is_a_bus_error_with_the_report(channel: str, error: Exception) -> None:
    bus = RaisingBus(channel, after=7, error=error)
    fake = FakeClock()
    streamer = canbus.SetpointStreamer(bus, period=0.01, clock=fake.clock, sleep=fake.sleep)
    with pytest.raises(ck.BusError) as info:
        streamer.stream(np.zeros((20, 4)))
    report = info.value.report
    assert isinstance(report, canbus.StreamReport)
    assert report.frames_sent == 7 and not report.completed
    assert report.stop_reason is not None and report.stop_reason.kind is canbus.StopKind.BUS_ERROR
    assert type(error).__name__ in report.stop_reason.detail
    bus.shutdown()


# -- the report ---------------------------------------------------------------------


def test_the_report_validates_itself_and_hands_out_read_only_arrays() -> None:
    times = np.array([0.0, 0.01, 0.03])
    report = canbus.StreamReport(5, 3, False, 0.01, times, None, 1, np.array([0, 1, 3]))
    times[0] = 99.0
    assert report.send_times[0] == 0.0 and not report.send_times.flags.writeable
    np.testing.assert_allclose(report.deviation, [0.0, 0.0, 0.0], atol=1e-15)
    with pytest.raises(ck.InvalidArgumentError, match="sent_index"):
        canbus.StreamReport(5, 3, False, 0.01, times, None, 1, np.array([0, 3, 1]))
    with pytest.raises(ck.InvalidArgumentError, match="completed"):
        canbus.StreamReport(5, 3, True, 0.01, times)
    with pytest.raises(ck.InvalidArgumentError, match="stop_reason"):
        canbus.StreamReport(5, 3, False, 0.01, times, "stopped")  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="code"):
        canbus.StopReason(canbus.StopKind.FAULT, ("waist",))
    assert str(canbus.StopReason(canbus.StopKind.FAULT, ("waist",), 1)) == "fault: waist code 1"


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"period": 0.0}, "period"),
        ({"period": 1e300}, "period"),
        ({"period": 2**1100}, "period"),
        ({"spin": 0.5}, "spin"),
        ({"arm": "paper"}, "arm"),
        ({"codec": object()}, "codec"),
        ({"clock": 3.0}, "clock"),
        ({"sleep": "zzz"}, "sleep"),
    ],
)
def test_constructor_arguments(bus: can.BusABC, kwargs: dict[str, Any], argument: str) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        canbus.SetpointStreamer(bus, **kwargs)
    assert info.value.argument == argument


def test_stream_arguments(bus: can.BusABC) -> None:
    streamer = canbus.SetpointStreamer(bus, period=0.001)
    with pytest.raises(ck.InvalidArgumentError, match="should_stop"):
        streamer.stream(np.zeros((2, 4)), should_stop=lambda: "stop")  # type: ignore[arg-type,return-value]
    with pytest.raises(ck.InvalidArgumentError, match="on_frame"):
        streamer.stream(np.zeros((2, 4)), on_frame=1)  # type: ignore[arg-type]
    with pytest.raises(ck.ShapeError, match="q"):
        streamer.stream(np.zeros(4))
    with pytest.raises(ck.InvalidArgumentError, match="bus"):
        canbus.SetpointStreamer(None)


def test_a_replan_mid_stream_continues_from_its_row_on_the_bus(
    bus: can.BusABC, capture: can.BusABC
) -> None:
    start = np.radians([0.0, 45.0, -60.0, 15.0])
    plan = ck.sampled_cycloidal(start, start + 0.2, 0.4, 0.001)
    codec = canbus.Codec()
    switched: list[np.ndarray] = []
    rows: list[int] = []

    def replan(k: int) -> np.ndarray | None:
        if k < 150 or switched:  # the first row from 150 on (a slow host may skip some)
            return None
        rows.append(k)
        new = ck.retarget(
            plan.q[k], plan.dq[k], plan.ddq[k], start, vmax=2.0, amax=8.0, jmax=80.0, period=0.001
        )
        switched.append(np.asarray(new.q))
        return np.asarray(new.q)

    streamer = canbus.SetpointStreamer(bus, period=0.001, vmax=2.0, amax=8.0)  # the plan's own
    report = streamer.stream(plan.q, replan=replan)
    assert report.completed and switched
    expected = np.concatenate([plan.q[: rows[0]], switched[0]])
    assert report.frames_planned == len(expected)
    got = [codec.decode_setpoint(bytes(f.data))[0] for f in drain(capture)]
    sent = np.array(got)
    # each frame is its row, to the wire's 0.01 deg step: the rows of the new plan follow on
    np.testing.assert_allclose(sent, expected[report.sent_index], atol=np.radians(0.01))
    np.testing.assert_allclose(sent[-1], start, atol=np.radians(0.01))


def test_a_replan_outside_the_limits_raises(bus: can.BusABC) -> None:
    streamer = canbus.SetpointStreamer(bus, period=0.001)
    with pytest.raises(ck.JointLimitError):
        streamer.stream(np.zeros((3, 4)), replan=lambda k: np.full((2, 4), 2.0) if k == 1 else None)
    with pytest.raises(ck.InvalidArgumentError, match="replan"):
        streamer.stream(np.zeros((2, 4)), replan=3)  # type: ignore[arg-type]


def test_a_trajectory_on_the_period_streams_its_q(bus: can.BusABC, capture: can.BusABC) -> None:
    move = ck.sampled_cycloidal(np.zeros(4), np.radians([10.0, 20.0, -15.0, 5.0]), 0.05, 0.001)
    fast = canbus.SetpointStreamer(bus, period=0.001, vmax=20.0, amax=2000.0)  # a 50 ms move
    report = fast.stream(move)
    assert report.completed and report.frames_planned == move.n_samples == 51
    codec = canbus.Codec()
    sent = [codec.decode_setpoint(bytes(f.data))[0] for f in drain(capture)]
    np.testing.assert_allclose(sent[-1], move.q[-1], atol=math.radians(0.005))


def test_a_trajectory_on_another_period_is_refused_and_nothing_sent(
    bus: can.BusABC, capture: can.BusABC
) -> None:
    move = ck.sampled_cycloidal(np.zeros(4), np.radians([10.0, 20.0, -15.0, 5.0]), 0.1)
    with pytest.raises(ck.InvalidArgumentError, match=r"q: .*sampled every 0\.001 s") as info:
        canbus.SetpointStreamer(bus, period=0.001).stream(move)
    assert info.value.argument == "q" and "0.01 s" in str(info.value)
    assert drain(capture) == []
