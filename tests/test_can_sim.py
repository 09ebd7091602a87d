"""The simulated joint controllers: refused when they could not speak, never silent when faulty."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import can
import numpy as np
import pytest

import cukekin as ck
from cukekin import canbus

CODEC = canbus.Codec()


def ask(bus: can.BusABC, request: int) -> None:
    data = CODEC.encode_request(request)
    bus.send(can.Message(arbitration_id=CODEC.request_id, data=data, is_extended_id=False))


def statuses(bus: can.BusABC, wait: float = 0.2) -> list[canbus.JointStatus]:
    found = []
    deadline = time.perf_counter() + wait
    while (left := deadline - time.perf_counter()) > 0:
        frame = bus.recv(timeout=left)
        if frame is not None and frame.arbitration_id in CODEC.status_ids:
            found.append(CODEC.decode_status(frame.arbitration_id, bytes(frame.data)))
    return found


@pytest.mark.parametrize("angle", [6.0, -6.0, math.nan, math.inf, 2**1100, [0.0], "0"])
def test_a_start_angle_the_status_frame_cannot_carry_is_refused(channel: str, angle: Any) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        canbus.SimulatedJoint(0, angle, channel=channel)
    assert info.value.argument == "start_angle"


def test_an_unencodable_reading_is_an_encoder_fault_not_silence(
    channel: str, open_bus: Callable[[], Any]
) -> None:
    # noise of 300 deg: sooner or later a reading beyond the frame's +-327.67 deg
    node = canbus.SimulatedJoint(
        1, 0.5, canbus.ServoModel(noise_std=math.radians(300.0)), channel=channel
    ).start()
    bus = open_bus()
    try:
        seen: list[canbus.JointStatus] = []
        for request in range(60):
            ask(bus, request)
            seen += statuses(bus, 0.02)
            if any(s.fault for s in seen):
                break
        faulted = [s for s in seen if s.fault]
        assert faulted and faulted[0].fault_code == 2 and not faulted[0].ready
        assert abs(math.degrees(faulted[0].angle)) <= 327.67 + 1e-9
        ask(bus, 99)  # the node still answers after the fault
        later = statuses(bus)
        assert later and later[-1].fault and later[-1].fault_code == 2
    finally:
        bus.shutdown()
        node.stop()


def test_a_node_answers_every_request_once(channel: str, open_bus: Callable[[], Any]) -> None:
    seed: Any = np.int64(4)  # numpy integers are accepted
    node = canbus.SimulatedJoint(3, -0.25, channel=channel, seed=seed).start()
    bus = open_bus()
    try:
        for request in range(3):
            ask(bus, request)
        got = statuses(bus)
    finally:
        bus.shutdown()
        node.stop()
    assert [s.counter for s in got] == [0, 1, 2]
    assert all(s.joint == 3 and s.angle == pytest.approx(-0.25, abs=1e-4) for s in got)
    assert node.stats == canbus.NodeStats(requests=3)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"joint": -1}, "joint"),
        ({"joint": 4}, "joint"),
        ({"joint": 1.0}, "joint"),
        ({"model": "servo"}, "model"),
        ({"seed": -1}, "seed"),
        ({"interface": None}, "interface"),
        ({"channel": 3}, "channel"),
    ],
)
def test_constructor_arguments(channel: str, kwargs: dict[str, Any], argument: str) -> None:
    args: dict[str, Any] = {"joint": 0, "channel": channel, **kwargs}
    joint = args.pop("joint")
    with pytest.raises(ck.InvalidArgumentError) as info:
        canbus.SimulatedJoint(joint, **args)
    assert info.value.argument == argument


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"lag": -1.0}, "lag"),
        ({"lag": math.nan}, "lag"),
        ({"dead_band": 1e300}, "dead_band"),
        ({"dead_band": 7.0}, "dead_band"),
        ({"noise_std": "0"}, "noise_std"),
        ({"noise_std": -0.1}, "noise_std"),
        ({"fault_after": -0.1}, "fault_after"),
        ({"silent": 1}, "silent"),
        ({"silent_after": 2**1100}, "silent_after"),
    ],
)
def test_servo_model_arguments(kwargs: dict[str, Any], argument: str) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        canbus.ServoModel(**kwargs)
    assert info.value.argument == argument
    lag: Any = np.float32(0.5)
    assert canbus.ServoModel(lag=lag, fault_after=1).fault_after == 1.0


def test_start_simulated_joints_leaves_nothing_running_on_bad_input(channel: str) -> None:
    import threading

    threads = threading.active_count()
    with pytest.raises(ck.InvalidArgumentError, match="start"):
        canbus.start_simulated_joints([0.0, 0.0, 0.0, 6.0], channel=channel)
    with pytest.raises(ck.InvalidArgumentError, match="models"):
        canbus.start_simulated_joints(models=[canbus.ServoModel()] * 3, channel=channel)
    with pytest.raises(ck.InvalidArgumentError, match="start"):
        canbus.start_simulated_joints([0.0, 0.0], channel=channel)
    assert threading.active_count() == threads


def test_the_servo_model_is_in_radians_and_the_degree_keywords_warn() -> None:
    model = canbus.ServoModel(dead_band=0.01, noise_std=0.002)
    assert (model.dead_band, model.noise_std) == (0.01, 0.002)
    assert canbus.ServoModel().dead_band == math.radians(0.5) == canbus.DEAD_BAND
    with pytest.warns(DeprecationWarning, match="precision=.*dead_band="):
        old = canbus.ServoModel(precision=0.2, noise_std=math.radians(0.05))
    with pytest.warns(DeprecationWarning, match="noise=.*noise_std="):
        assert canbus.ServoModel(noise=0.05).noise_std == math.radians(0.05)
    assert old.dead_band == math.radians(0.2) and old.noise_std == math.radians(0.05)
    with pytest.warns(DeprecationWarning, match="precision"):
        positional = canbus.ServoModel(0.05, 0.2)
    assert positional.dead_band == math.radians(0.2)
    with pytest.warns(DeprecationWarning, match="dead_band"):
        assert old.precision == pytest.approx(0.2)
    with pytest.warns(DeprecationWarning, match="noise_std"):
        assert old.noise == pytest.approx(0.05)
    with pytest.warns(DeprecationWarning), pytest.raises(ck.InvalidArgumentError) as info:
        canbus.ServoModel(precision=400.0)
    assert info.value.argument == "precision"
    with pytest.raises(ck.InvalidArgumentError) as info:
        canbus.ServoModel(precision=0.2, dead_band=0.01)
    assert info.value.argument == "precision"


def test_a_simulated_joint_shows_where_it_is(channel: str) -> None:
    node = canbus.SimulatedJoint(2, -0.5, channel=channel)
    try:
        assert repr(node) == (
            f"SimulatedJoint(2 elbow, angle -0.5 rad, target -0.5 rad, not running, "
            f"channel {channel!r})"
        )
        node.start()
        assert "running," in repr(node) and "not running" not in repr(node)
    finally:
        node.stop()
