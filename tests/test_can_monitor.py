"""The upper monitor's safety: limits from the arm, starts refused, stops, duplicate nodes."""

from __future__ import annotations

import ast
import math
import subprocess
import sys
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import can
import numpy as np
import pytest

import cukekin as ck
from cukekin import canbus

START = np.radians([0.0, 45.0, -60.0, 15.0])
TARGETS = [[0.70, 0.20, 0.67], [0.55, -0.25, 0.80], [0.75, -0.15, 0.45]]
FAST = canbus.ServoModel(lag=0.01, dead_band=math.radians(0.2))


class Capture:
    """Every SETPOINT frame on a channel, decoded, from a thread."""

    def __init__(self, channel: str) -> None:
        self.bus = can.Bus(interface="virtual", channel=channel)
        self.codec = canbus.Codec()
        self.setpoints: list[np.ndarray] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            frame = self.bus.recv(timeout=0.005)
            if frame is not None and frame.arbitration_id == self.codec.setpoint_id:
                self.setpoints.append(self.codec.decode_setpoint(bytes(frame.data))[0])

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
        self.bus.shutdown()


@pytest.fixture
def capture(channel: str) -> Iterator[Capture]:
    capture = Capture(channel)
    yield capture
    capture.close()


def nodes_at(start: Any, channel: str, models: Any = FAST) -> list[canbus.SimulatedJoint]:
    return canbus.start_simulated_joints(start, models, channel=channel)


def stop_all(nodes: list[canbus.SimulatedJoint]) -> None:
    for node in nodes:
        node.stop()


def test_a_start_outside_the_limits_is_refused_and_nothing_is_sent(
    channel: str, open_bus: Callable[[], Any], capture: Capture
) -> None:
    # a waist that powers up at 2.0 rad (its limits are +-90 deg)
    nodes = nodes_at([2.0, *START[1:]], channel)
    bus = open_bus()
    try:
        with (
            canbus.UpperMonitor(bus, watchdog=0.5) as monitor,
            pytest.raises(ck.JointLimitError) as info,
        ):
            monitor.run([TARGETS[0]])
    finally:
        bus.shutdown()
        stop_all(nodes)
    assert info.value.joint == "waist"
    assert info.value.value == pytest.approx(2.0, abs=math.radians(0.005))
    assert (info.value.lower, info.value.upper) == (-math.pi / 2, math.pi / 2)
    assert capture.setpoints == []


def test_every_setpoint_sent_is_within_the_limits(
    channel: str, open_bus: Callable[[], Any], capture: Capture
) -> None:
    nodes = nodes_at(START, channel)
    bus = open_bus()
    arm = ck.CucumberArm(vmax=2.0, amax=8.0)
    try:
        with canbus.UpperMonitor(bus, arm, settle=0.05, watchdog=0.5) as monitor:
            results = monitor.run(TARGETS)
    finally:
        bus.shutdown()
        stop_all(nodes)
    assert len(results) == 3 and all(r.stream.completed for r in results)
    sent = np.array(capture.setpoints)
    assert len(sent) == sum(r.stream.frames_sent for r in results) > 0
    assert (sent >= arm.lower).all() and (sent <= arm.upper).all()


def test_planning_limits_come_from_the_arm(open_bus: Callable[[], Any]) -> None:
    bus = open_bus()
    arm = ck.CucumberArm(vmax=[0.1, 0.2, 0.3, 0.4], amax=3.0)
    try:
        with canbus.UpperMonitor(bus, arm) as monitor:
            np.testing.assert_array_equal(monitor.vmax, arm.velocity_limit)
            np.testing.assert_array_equal(monitor.amax, arm.acceleration_limit)
        with canbus.UpperMonitor(bus, arm, vmax=1.5) as monitor:
            np.testing.assert_array_equal(monitor.vmax, [1.5] * 4)
            np.testing.assert_array_equal(monitor.amax, arm.acceleration_limit)
    finally:
        bus.shutdown()


def test_the_monitor_does_not_import_the_planners_defaults() -> None:
    for path in Path(canbus.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                names = {a.name for a in node.names}
                assert not names & {"DEFAULT_VMAX", "DEFAULT_AMAX"}, path.name


def test_a_stop_mid_move_ends_it_and_the_result_says_so(
    channel: str, open_bus: Callable[[], Any]
) -> None:
    nodes = nodes_at(START, channel)
    bus = open_bus()
    try:
        with canbus.UpperMonitor(bus, vmax=0.5, amax=1.0, settle=0.05, watchdog=0.5) as monitor:

            def progress(frame: int, frames: int) -> None:
                if frame >= 20:
                    monitor.stop()

            results = monitor.run(TARGETS, on_frame=progress)
    finally:
        bus.shutdown()
        stop_all(nodes)
    assert len(results) == 1  # the run does not go on to the next target
    report = results[0].stream
    assert report.stop_reason == canbus.StopReason(canbus.StopKind.STOPPED)
    assert not report.completed and 20 < report.frames_sent + report.frames_skipped < 24
    assert results[0].reported.shape == (report.frames_sent, 4)


def test_a_stop_between_moves_ends_the_run(channel: str, open_bus: Callable[[], Any]) -> None:
    nodes = nodes_at(START, channel)
    bus = open_bus()
    try:
        with canbus.UpperMonitor(bus, vmax=2.0, amax=8.0, settle=0.05, watchdog=0.5) as monitor:

            def progress(frame: int, frames: int) -> None:
                if frame == frames - 1:
                    monitor.stop()  # after the last set-point of the first move

            results = monitor.run(TARGETS, on_frame=progress)
    finally:
        bus.shutdown()
        stop_all(nodes)
    assert len(results) == 1 and results[0].stream.completed


def test_two_nodes_answering_as_one_joint_are_detected(
    channel: str, open_bus: Callable[[], Any], capture: Capture
) -> None:
    nodes = nodes_at(START, channel)
    twin = canbus.SimulatedJoint(0, 0.3, FAST, channel=channel).start()  # a second "waist"
    bus = open_bus()
    try:
        with canbus.UpperMonitor(bus, vmax=2.0, amax=8.0, watchdog=0.5) as monitor:
            with pytest.raises(canbus.DuplicateNode) as info:
                monitor.run(TARGETS)
            duplicates = monitor.stats.duplicate_frames
    finally:
        bus.shutdown()
        stop_all([*nodes, twin])
    assert info.value.joints == ("waist",) and duplicates > 0
    assert isinstance(info.value, ck.BusError) and "waist" in str(info.value)
    assert len(capture.setpoints) <= 10  # stopped within a few frames, not after the move


def test_identical_twins_are_detected_too(channel: str, open_bus: Callable[[], Any]) -> None:
    nodes = nodes_at(START, channel)
    twin = canbus.SimulatedJoint(2, START[2], FAST, channel=channel).start()
    bus = open_bus()
    try:
        with (
            canbus.UpperMonitor(bus, vmax=2.0, amax=8.0, watchdog=0.5) as monitor,
            pytest.raises(canbus.DuplicateNode) as info,
        ):
            monitor.run(TARGETS)
    finally:
        bus.shutdown()
        stop_all([*nodes, twin])
    assert info.value.joints == ("elbow",)


def test_a_single_node_per_joint_is_never_a_duplicate(
    channel: str, open_bus: Callable[[], Any]
) -> None:
    nodes = nodes_at(START, channel)
    bus = open_bus()
    try:
        with canbus.UpperMonitor(bus, vmax=2.0, amax=8.0, settle=0.05, watchdog=0.5) as monitor:
            for _ in range(5):
                monitor.report_angles()
            monitor.run(TARGETS[:2])
            stats = monitor.stats
    finally:
        bus.shutdown()
        stop_all(nodes)
    assert stats.duplicate_frames == 0 and stats.counter_gaps == 0


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"report_timeout": 1e300}, "report_timeout"),
        ({"settle": 1e300}, "settle"),
        ({"settle": 2**1100}, "settle"),
        ({"watchdog": math.inf}, "watchdog"),
        ({"period": 5.0}, "period"),
        ({"vmax": 0.0}, "vmax"),
        ({"vmax": [1.0, 2.0]}, "vmax"),
        ({"amax": "fast"}, "amax"),
        ({"pitch": 2**1100}, "pitch"),
        ({"pitch": math.nan}, "pitch"),
        ({"arm": ck.Arm}, "arm"),
    ],
)
def test_constructor_arguments(
    open_bus: Callable[[], Any], kwargs: dict[str, Any], argument: str
) -> None:
    bus = open_bus()
    threads = threading.active_count()
    try:
        with pytest.raises(ck.InvalidArgumentError) as info:
            canbus.UpperMonitor(bus, **kwargs)
    finally:
        bus.shutdown()
    assert info.value.argument == argument
    assert threading.active_count() == threads  # no receive thread left behind


def test_waits_are_bounded(open_bus: Callable[[], Any]) -> None:
    bus = open_bus()
    try:
        with canbus.UpperMonitor(bus, report_timeout=0.05) as monitor:
            for bad in (1e300, math.inf, -1.0, 0.0, "1"):
                with pytest.raises(ck.InvalidArgumentError, match="timeout"):
                    monitor.report_angles(timeout=bad)  # type: ignore[arg-type]
            with pytest.raises(ck.JointsSilent):
                monitor.report_angles(timeout=0.05)
            with pytest.raises(ck.InvalidArgumentError, match="targets"):
                monitor.run(42)  # type: ignore[arg-type]
            with pytest.raises(ck.ShapeError, match="q_start"):
                monitor.move(TARGETS[0], [0.0, 0.5])
    finally:
        bus.shutdown()


def test_the_cycle_result_validates_itself(channel: str, open_bus: Callable[[], Any]) -> None:
    nodes = nodes_at(START, channel)
    bus = open_bus()
    try:
        with canbus.UpperMonitor(bus, vmax=2.0, amax=8.0, settle=0.05, watchdog=0.5) as monitor:
            result = monitor.move(TARGETS[0], monitor.report_angles())
    finally:
        bus.shutdown()
        stop_all(nodes)
    assert not result.q_reached.flags.writeable and not result.reported.flags.writeable
    with pytest.raises(ck.InvalidArgumentError, match="stream"):
        canbus.CycleResult(
            result.target,
            result.q_start,
            result.q_command,
            result.q_reached,
            result.trajectory,
            "done",  # type: ignore[arg-type]
            result.reported,
        )
    with pytest.raises(ck.InvalidArgumentError, match="reported"):
        canbus.CycleResult(
            result.target,
            result.q_start,
            result.q_command,
            result.q_reached,
            result.trajectory,
            result.stream,
            result.reported[:-1],
        )


def test_a_retarget_mid_move_switches_without_a_jump(
    channel: str, open_bus: Callable[[], Any], capture: Capture
) -> None:
    nodes = nodes_at(START, channel)
    bus = open_bus()
    vmax, amax, jmax = 0.5, 1.0, 10.0
    try:
        with canbus.UpperMonitor(
            bus, vmax=vmax, amax=amax, jmax=jmax, settle=0.05, watchdog=0.5
        ) as monitor:
            asked: list[int] = []

            def progress(frame: int, frames: int) -> None:
                # the fruit swung: the camera sees it elsewhere (``>=``: a loaded machine may
                # skip the frame numbered 40 itself)
                if frame >= 40 and not asked:
                    asked.append(frame)
                    monitor.retarget(TARGETS[1])

            result = monitor.move(TARGETS[0], START, on_frame=progress)
    finally:
        bus.shutdown()
        stop_all(nodes)
    arm = ck.CucumberArm()
    goal = np.array(arm.ik(TARGETS[1], q_near=START, strict=True).q)
    np.testing.assert_array_equal(result.target, TARGETS[1])
    np.testing.assert_allclose(result.q_command, goal, atol=1e-12)
    plan = result.trajectory
    np.testing.assert_allclose(plan.q[-1], goal, atol=1e-12)
    np.testing.assert_array_equal(plan.dq[-1], 0.0)
    assert result.stream.completed
    # the original cycloid, to find the row where the plans part
    first = np.array(arm.ik(TARGETS[0], q_near=START, strict=True).q)
    duration = float(ck.min_duration(START, first, vmax, amax))
    cycloid = ck.sampled_cycloidal(START, first, duration, 0.01)
    split = int(np.argmax(np.abs(plan.q[: cycloid.n_samples] - cycloid.q).max(axis=1) > 0))
    assert 40 < split <= 45
    # at the switch the state is the cycloid's: no jump in q, dq or ddq ...
    for name in ("q", "dq", "ddq"):
        np.testing.assert_array_equal(
            getattr(plan, name)[split - 1], getattr(cycloid, name)[split - 1]
        )
    # ... and from there every step is within the limits, the jerk included
    h = 0.01
    assert (np.abs(np.diff(plan.q, axis=0)) <= vmax * h * (1 + 1e-9)).all()
    assert (np.abs(np.diff(plan.dq, axis=0)) <= amax * h * (1 + 1e-9)).all()
    assert (np.abs(np.diff(plan.ddq[split - 1 :], axis=0)) <= jmax * h * (1 + 1e-9)).all()
    # and what went on the bus is that plan
    sent = np.array(capture.setpoints)
    assert len(sent) == result.stream.frames_sent
    np.testing.assert_allclose(sent, plan.q[result.stream.sent_index], atol=np.radians(0.01))


def test_an_unreachable_retarget_is_refused_in_the_callers_thread(
    open_bus: Callable[[], Any],
) -> None:
    bus = open_bus()
    try:
        with canbus.UpperMonitor(bus) as monitor:
            with pytest.raises(ck.UnreachableTarget):
                monitor.retarget([5.0, 5.0, 5.0])
            with pytest.raises(ck.InvalidArgumentError) as info:
                monitor.retarget([0.7, 0.2])
            assert str(info.value).startswith("target")
        with pytest.raises(ck.InvalidArgumentError) as info:
            canbus.UpperMonitor(bus, jmax=0.0)
        assert str(info.value).startswith("jmax")
    finally:
        bus.shutdown()


def test_an_unreachable_target_gets_its_own_result_and_the_run_goes_on(
    channel: str, open_bus: Callable[[], Any]
) -> None:
    bus = open_bus()
    nodes = nodes_at(START, channel)
    try:
        with canbus.UpperMonitor(bus, settle=0.05) as monitor:
            results = monitor.run([[2.0, 0.0, 0.0], TARGETS[0], [0.5, 0.0, -0.3]])
    finally:
        stop_all(nodes)
        bus.shutdown()
    assert [r.moved for r in results] == [False, True, False]
    far, reached, under = results
    assert far.reason is not None and "outside the annulus" in far.reason
    assert under.reason is not None and "shoulder" in under.reason
    np.testing.assert_array_equal(far.q_command, far.q_start)
    np.testing.assert_array_equal(far.q_reached, far.q_start)
    assert far.stream.frames_sent == 0 and far.trajectory.n_samples == 1
    np.testing.assert_allclose(far.target, [2.0, 0.0, 0.0])
    # the next move starts where the joints are, and the one after from its last set-point
    np.testing.assert_allclose(reached.q_start, START, atol=math.radians(0.5))
    np.testing.assert_array_equal(under.q_start, reached.q_command)
    with pytest.raises(ck.InvalidArgumentError) as info:
        canbus.CycleResult.unreachable([1.0, 0.0], START, ck.UnreachableTarget((1, 0, 0), "far"))
    assert info.value.argument == "target"


def test_canbus_is_an_attribute_of_cukekin_without_loading_it_at_import() -> None:
    code = (
        "import sys, cukekin\n"
        "assert 'cukekin.canbus' not in sys.modules and 'can' not in sys.modules\n"
        "print(cukekin.canbus.SetpointStreamer.__name__)\n"
        "try:\n    cukekin.no_such_thing\nexcept AttributeError as e:\n    print(e)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [
        "SetpointStreamer",
        "module 'cukekin' has no attribute 'no_such_thing'",
    ]
