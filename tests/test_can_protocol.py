"""The protocol: the DBC decodes with cantools, the codec is exact to the resolution."""

from __future__ import annotations

import math
from typing import Any

import cantools
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cukekin as ck
from cukekin import canbus

CODEC = canbus.Codec()
STEP = math.radians(0.01)
ANGLES = hnp.arrays(np.float64, 4, elements=st.floats(-math.radians(163.83), math.radians(163.83)))


def test_dbc_loads_with_cantools_and_has_the_frames() -> None:
    db: Any = cantools.database.load_file(str(canbus.DBC_PATH))
    names = {m.name: (m.frame_id, m.length) for m in db.messages}
    assert names["SETPOINT"] == (0x100, 8)
    assert names["REPORT_REQUEST"] == (0x080, 1)
    assert [names[f"{j.upper()}_STATUS"] for j in canbus.JOINTS] == [
        (0x181, 5),
        (0x182, 5),
        (0x183, 5),
        (0x184, 5),
    ]
    assert all(not m.is_extended_frame for m in db.messages)  # CAN 2.0A, 11-bit
    setpoint = db.get_message_by_name("SETPOINT")
    for k in range(4):
        signal = setpoint.get_signal_by_name(f"theta{k + 1}")
        assert signal.scale == 0.01 and signal.unit == "deg"
        assert signal.minimum <= -90 and signal.maximum >= 90  # each joint's whole range


@given(ANGLES, st.integers(0, 1000))
def test_setpoint_round_trip_exact_to_the_resolution(q: np.ndarray, counter: int) -> None:
    data = CODEC.encode_setpoint(q, counter)
    assert len(data) == 8
    decoded, got_counter = CODEC.decode_setpoint(data)
    assert got_counter == counter % 16
    assert np.abs(decoded - q).max() <= STEP / 2 * (1 + 1e-9)
    again, _ = CODEC.decode_setpoint(CODEC.encode_setpoint(decoded, counter))
    np.testing.assert_array_equal(again, decoded)  # a decoded value encodes to itself


@given(ANGLES, st.integers(0, 15))
def test_cantools_decodes_our_frames_to_the_same_degrees(q: np.ndarray, counter: int) -> None:
    db: Any = cantools.database.load_file(str(canbus.DBC_PATH))
    decoded = db.decode_message(0x100, CODEC.encode_setpoint(q, counter))
    ours, _ = CODEC.decode_setpoint(CODEC.encode_setpoint(q, counter))
    np.testing.assert_allclose(
        [decoded[f"theta{k + 1}"] for k in range(4)], np.degrees(ours), atol=1e-9
    )
    assert decoded["counter"] == counter


@given(
    st.integers(0, 3),
    st.floats(-math.radians(327), math.radians(327)),
    st.booleans(),
    st.integers(0, 15),
)
def test_status_round_trip(joint: int, angle: float, fault: bool, counter: int) -> None:
    data = CODEC.encode_status(
        joint, angle, fault=fault, counter=counter, setpoint_counter=7, fault_code=2 if fault else 0
    )
    status = CODEC.decode_status(CODEC.status_ids[joint], data)
    assert status.joint == joint and status.fault == fault and status.ready
    assert status.counter == counter and status.setpoint_counter == 7
    assert abs(status.angle - angle) <= STEP / 2 * (1 + 1e-9)


@pytest.mark.parametrize(
    "bad",
    [
        [0.0, 0.0, math.radians(163.9), 0.0],
        [math.nan, 0, 0, 0],
        [0, 0, 0, -math.inf],
        [0, math.radians(-164), 0, 0],
    ],
)
def test_out_of_range_or_non_finite_is_refused(bad: list[float]) -> None:
    with pytest.raises(ck.FrameEncodeError) as info:
        CODEC.encode_setpoint(np.array(bad), 0)
    assert info.value.signal.startswith("theta")
    trajectory = np.zeros((5, 4))
    trajectory[3] = bad
    with pytest.raises(ck.FrameEncodeError) as info:
        CODEC.encode_trajectory(trajectory)
    assert info.value.sample == 3
    with pytest.raises(ck.FrameEncodeError):
        CODEC.encode_status(0, math.inf)


def test_bus_load_of_the_10ms_cycle() -> None:
    assert canbus.frame_bits(8, worst_case_stuffing=False) == 111
    assert canbus.frame_bits(8) == 135
    best, worst = canbus.bus_load({8: 1, 5: 4})  # one set-point, four status frames
    assert math.isclose(best, (111 + 4 * 87) / 1e4) and worst < 0.06
