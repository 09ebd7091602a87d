"""Regressions of the CAN side's review: limits of every step, stops, stalls, starts."""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Callable, Iterator
from typing import Any

import can
import numpy as np
import pytest

import cukekin as ck
from cukekin import canbus
from tests.can_fakes import FakeClock, StallingBus

ARM = ck.CucumberArm()
START = np.radians([0.0, 45.0, -60.0, 15.0])
TARGETS = [[0.70, 0.20, 0.67], [0.55, -0.25, 0.80], [0.75, -0.15, 0.45], [0.70, 0.20, 0.67]]


def drain(bus: can.BusABC) -> list[np.ndarray]:
    codec = canbus.Codec()
    frames = []
    while (frame := bus.recv(timeout=0.05)) is not None:
        if frame.arbitration_id == codec.setpoint_id:
            frames.append(codec.decode_setpoint(bytes(frame.data))[0])
    return frames


def fast_streamer(bus: can.BusABC) -> canbus.SetpointStreamer:
    fake = FakeClock()
    return canbus.SetpointStreamer(bus, period=0.01, clock=fake.clock, sleep=fake.sleep)


def move(start: Any, goal: Any, period: float = 0.01) -> ck.Trajectory:
    vmax, amax = ARM.velocity_limit, ARM.acceleration_limit
    duration = float(ck.min_duration(start, goal, vmax, amax))
    return ck.sampled_cycloidal(start, goal, max(duration, period), period)


# -- 1. every step within vmax and amax --------------------------------------------


def test_full_range_jumps_are_refused_and_nothing_sent(
    bus: can.BusABC, capture: can.BusABC
) -> None:
    lo, hi = ARM.lower, ARM.upper
    with pytest.raises(canbus.SetpointStepError) as info:
        fast_streamer(bus).stream(np.array([lo, hi, lo, hi]))
    error = info.value
    assert isinstance(error, ck.InvalidArgumentError)
    assert error.argument == "q" and error.quantity == "velocity" and error.sample == 1
    assert error.limit == pytest.approx(0.5) and "nothing was sent" in str(error)
    assert drain(capture) == []


def test_an_acceleration_jump_is_refused(bus: can.BusABC, capture: can.BusABC) -> None:
    q = np.tile(START, (20, 1))
    q[10:, 0] += np.arange(10) * 0.5 * 0.01  # at rest, then at vmax at once
    with pytest.raises(canbus.SetpointStepError) as info:
        fast_streamer(bus).stream(q)
    assert info.value.quantity == "acceleration" and info.value.sample == 11
    assert drain(capture) == []
    fast_streamer(bus).stream(move(START, START + 0.3))  # a planned move passes


def test_a_replan_that_jumps_is_refused_and_the_stream_stops_before_it(
    bus: can.BusABC, capture: can.BusABC
) -> None:
    plan = move(START, START + 0.2)

    def replan(k: int) -> np.ndarray | None:
        return np.tile(START + 0.5, (5, 1)) if k == 7 else None

    with pytest.raises(canbus.SetpointStepError) as info:
        fast_streamer(bus).stream(plan, replan=replan)
    error = info.value
    assert error.argument == "replan" and error.sample == 0
    assert error.report is not None and error.report.frames_sent == 7
    assert not error.report.completed
    assert "7 frames were sent" in str(error) and "nothing was sent" not in str(error)
    assert len(drain(capture)) == 7


# -- 2. the next move starts from the last set-point ---------------------------------


def test_each_move_after_a_completed_one_starts_from_its_last_setpoint(
    channel: str, open_bus: Callable[[], Any]
) -> None:
    bus = open_bus()
    noisy = canbus.ServoModel(lag=0.01, noise_std=math.radians(0.3))
    nodes = canbus.start_simulated_joints(START, noisy, channel=channel)
    try:
        with canbus.UpperMonitor(bus, vmax=2.0, amax=8.0, settle=0.05, watchdog=0.5) as monitor:
            results = monitor.run(TARGETS)
    finally:
        for node in nodes:
            node.stop()
        bus.shutdown()
    assert len(results) == 4 and all(r.stream.completed for r in results)
    h = monitor.period
    for before, after in itertools.pairwise(results):
        np.testing.assert_array_equal(after.q_start, before.q_command)
        np.testing.assert_array_equal(after.trajectory.q[0], before.trajectory.q[-1])
        first = np.abs(after.trajectory.q[1] - before.trajectory.q[-1])
        assert (first <= 2.0 * h * (1 + 1e-6)).all()


# -- 3. a stall delays the motion, it never skips ahead --------------------------------


def test_a_stall_delays_the_stream_and_every_step_stays_within_vmax(channel: str) -> None:
    fake = FakeClock()
    bus = StallingBus(channel, fake, at=20, stall=0.25)
    streamer = canbus.SetpointStreamer(bus, period=0.01, clock=fake.clock, sleep=fake.sleep)
    plan = move(START, START + 0.4)
    report = streamer.stream(plan)
    bus.shutdown()
    assert report.completed and report.frames_skipped == 0
    assert report.frames_sent == plan.n_samples
    np.testing.assert_array_equal(report.sent_index, np.arange(plan.n_samples))
    assert report.delay == pytest.approx(0.25, abs=0.02)
    assert np.diff(bus.sent_at).min() > 0.009  # no burst after the stall


# -- 4. a stop asked before stream() or run() is not lost ------------------------------


def test_a_stop_before_stream_latches_until_a_stream_acts_on_it(
    bus: can.BusABC, capture: can.BusABC
) -> None:
    streamer = fast_streamer(bus)
    streamer.stop()
    report = streamer.stream(np.tile(START, (5, 1)))
    assert report.frames_sent == 0 and report.stop_reason is not None
    assert report.stop_reason.kind is canbus.StopKind.STOPPED
    assert streamer.stream(np.tile(START, (5, 1))).completed  # consumed: the next one runs
    assert len(drain(capture)) == 5


def test_a_stop_before_run_is_not_lost(channel: str, open_bus: Callable[[], Any]) -> None:
    capture = open_bus()
    bus = open_bus()
    nodes = canbus.start_simulated_joints(START, canbus.ServoModel(lag=0.01), channel=channel)
    try:
        with canbus.UpperMonitor(bus, vmax=2.0, amax=8.0, settle=0.05, watchdog=0.5) as monitor:
            monitor.stop()
            assert monitor.run(TARGETS[:1]) == []
            assert drain(capture) == []
            monitor.stop()
            result = monitor.move(TARGETS[0], START)
            assert result.stream.frames_sent == 0
            assert result.stream.stop_reason is not None
            assert result.stream.stop_reason.kind is canbus.StopKind.STOPPED
            assert monitor.run(TARGETS[:1])[0].stream.completed  # consumed
    finally:
        for node in nodes:
            node.stop()
        bus.shutdown()
        capture.shutdown()


# -- 5. a joint resting on its limit with a noisy encoder -------------------------------


def test_a_start_just_beyond_a_limit_is_clamped_onto_it(bus: can.BusABC) -> None:
    with canbus.UpperMonitor(bus) as monitor:
        q = monitor.check_start([0.0, 0.0, 0.00105, 0.0])  # elbow on its 0 rad limit
        np.testing.assert_array_equal(q, [0.0, 0.0, 0.0, 0.0])
        assert q[2] <= 0.0 and monitor.check_start([0.0, -0.001, 0.0, 0.0])[1] == 0.0
        with pytest.raises(ck.JointLimitError) as info:
            monitor.check_start([0.0, 0.0, canbus.START_TOLERANCE + 1e-3, 0.0])
    assert info.value.joint == "elbow"


def test_a_noisy_arm_resting_on_a_limit_runs(channel: str, open_bus: Callable[[], Any]) -> None:
    bus = open_bus()
    noisy = canbus.ServoModel(noise_std=math.radians(0.3))
    nodes = canbus.start_simulated_joints([0.0, 0.0, 0.0, 0.0], noisy, channel=channel, seed=3)
    try:
        with canbus.UpperMonitor(bus, settle=0.05, watchdog=0.5) as monitor:
            for _ in range(5):  # readings on both sides of the elbow's 0 rad limit
                monitor.check_start(monitor.report_angles())
    finally:
        for node in nodes:
            node.stop()
        bus.shutdown()


# -- 6. very wide limits ----------------------------------------------------------------


@pytest.mark.parametrize("wide", [1e17, 1e300])
def test_very_wide_limits_clip_to_the_counts_range(bus: can.BusABC, wide: float) -> None:
    arm = ck.CucumberArm(lower=[-wide] * 4, upper=[wide] * 4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        streamer = canbus.SetpointStreamer(bus, period=0.01, arm=arm, vmax=1.0, amax=1.0)
        counts = streamer.setpoint_counts(np.tile(START, (3, 1)))
    np.testing.assert_array_equal(counts[0], canbus.Codec().setpoint_counts(START[None])[0])


# -- 7. replans that cannot be sent say what was sent ------------------------------------


def test_an_empty_replan_is_a_clear_error_with_the_report(
    bus: can.BusABC, capture: can.BusABC
) -> None:
    plan = move(START, START + 0.2)
    with pytest.raises(ck.InvalidArgumentError) as info:
        fast_streamer(bus).stream(plan, replan=lambda k: np.zeros((0, 4)) if k == 4 else None)
    assert not isinstance(info.value, IndexError)
    assert info.value.argument == "replan" and "4 frames were sent" in str(info.value)
    assert info.value.report.frames_sent == 4  # type: ignore[attr-defined]
    assert len(drain(capture)) == 4


def test_a_nan_replan_says_what_was_sent(bus: can.BusABC, capture: can.BusABC) -> None:
    plan = move(START, START + 0.2)
    with pytest.raises(ck.FrameEncodeError) as info:
        fast_streamer(bus).stream(plan, replan=lambda k: np.full((3, 4), np.nan) if k else None)
    text = str(info.value)
    assert "nothing was sent" not in text and "1 frame were sent" in text
    assert len(drain(capture)) == 1


# -- 8. a failing target source keeps the results so far ----------------------------------


def test_a_raising_generator_keeps_the_results_gathered(
    channel: str, open_bus: Callable[[], Any]
) -> None:
    bus = open_bus()
    nodes = canbus.start_simulated_joints(START, canbus.ServoModel(lag=0.01), channel=channel)

    def source() -> Iterator[list[float]]:
        yield TARGETS[0]
        raise RuntimeError("camera lost")

    try:
        with (
            canbus.UpperMonitor(bus, vmax=2.0, amax=8.0, settle=0.05, watchdog=0.5) as monitor,
            pytest.raises(RuntimeError, match="camera") as info,
        ):
            monitor.run(source())
    finally:
        for node in nodes:
            node.stop()
        bus.shutdown()
    results = info.value.results  # type: ignore[attr-defined]
    assert len(results) == 1 and results[0].stream.completed


def test_the_step_limits_are_arguments(bus: can.BusABC) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        canbus.SetpointStreamer(bus, vmax=0.0)
    assert info.value.argument == "vmax"
    with pytest.raises(ck.InvalidArgumentError) as info:
        canbus.SetpointStreamer(bus, amax=[1.0, 2.0])
    assert info.value.argument == "amax"
