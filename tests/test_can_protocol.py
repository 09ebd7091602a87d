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


DB: Any = cantools.database.load_file(str(canbus.DBC_PATH))


def test_dbc_loads_with_cantools_and_has_the_frames() -> None:
    names = {m.name: (m.frame_id, m.length) for m in DB.messages}
    assert names["REPORT_REQUEST"] == (0x020, 1)
    assert names["SETPOINT"] == (0x021, 8)
    assert [names[f"{j.upper()}_STATUS"] for j in canbus.JOINTS] == [
        (0x022, 5),
        (0x023, 5),
        (0x024, 5),
        (0x025, 5),
    ]
    assert all(not m.is_extended_frame for m in DB.messages)  # CAN 2.0A, 11-bit
    setpoint = DB.get_message_by_name("SETPOINT")
    for k in range(4):
        signal = setpoint.get_signal_by_name(f"theta{k + 1}")
        assert signal.scale == 0.01 and signal.unit == "deg"
        assert signal.minimum <= -90 and signal.maximum >= 90  # each joint's whole range
    assert (CODEC.request_id, CODEC.setpoint_id, CODEC.status_ids) == (
        0x020,
        0x021,
        (0x022, 0x023, 0x024, 0x025),
    )


def _canopen_predefined() -> set[int]:
    """CiA 301's predefined connection set for node ids 1..127, and its restricted ids."""
    ids = {0x000, 0x080, 0x100}  # NMT, SYNC, TIME
    for base in (0x080, 0x180, 0x200, 0x280, 0x300, 0x380, 0x400, 0x480, 0x500, 0x580, 0x600):
        ids |= {base + node for node in range(1, 128)}  # EMCY, TPDO/RPDO 1-4, SDO
    ids |= {0x700 + node for node in range(1, 128)}  # heartbeat
    ids |= set(range(0x101, 0x181)) | {0x7E4, 0x7E5}  # restricted (CANopen safety), LSS
    return ids


def test_identifiers_stay_clear_of_canopen() -> None:
    ours = {m.frame_id for m in DB.messages}
    assert not ours & _canopen_predefined()
    # the request still beats the set-point, which beats the joints' reports
    assert CODEC.request_id < CODEC.setpoint_id < min(CODEC.status_ids)


def test_dbc_documents_cycle_times_comments_and_values() -> None:
    assert DB.get_message_by_name("SETPOINT").cycle_time == round(ck.CAN_PERIOD * 1000)
    assert DB.get_message_by_name("REPORT_REQUEST").cycle_time is None  # on event
    codes = {0: "none", 1: "drive fault", 2: "encoder fault", 3: "set-point timeout"}
    for message in DB.messages:
        assert message.comment, message.name
        for signal in message.signals:
            assert signal.comment, f"{message.name}.{signal.name}"
    for joint in canbus.JOINTS:
        status = DB.get_message_by_name(f"{joint.upper()}_STATUS")
        assert status.cycle_time == round(ck.CAN_PERIOD * 1000)
        assert dict(status.get_signal_by_name("fault_code").choices) == codes
        assert dict(status.get_signal_by_name("ready").choices) == {0: "not ready", 1: "ready"}
        assert dict(status.get_signal_by_name("fault").choices) == {0: "ok", 1: "fault"}
    tables = DB.dbc.value_tables
    assert dict(tables["FaultCode"]) == codes and set(tables) == {"Ready", "Fault", "FaultCode"}
    decoded = DB.decode_message(0x022, CODEC.encode_status(0, 0.1, fault=True, fault_code=2))
    assert str(decoded["fault_code"]) == "encoder fault" and str(decoded["fault"]) == "fault"


def test_counter_modulo_comes_from_the_dbc(tmp_path: Any) -> None:
    assert (
        CODEC.counter_modulo
        == 2 ** DB.get_message_by_name("SETPOINT").get_signal_by_name("counter").length
    )
    assert CODEC.follows(None, 7) and CODEC.follows(15, 0) and not CODEC.follows(3, 3)
    narrow = canbus.DBC_PATH.read_text().replace("60|4@1+ (1,0) [0|15]", "60|3@1+ (1,0) [0|7]")
    path = tmp_path / "narrow.dbc"
    path.write_text(narrow)
    with pytest.raises(ck.InvalidArgumentError, match=r"dbc: .*one length"):
        canbus.Codec(path)  # the set-point counter no longer matches the status counters
    wide = narrow.replace("|4@1+ (1,0) [0|15]", "|3@1+ (1,0) [0|7]")
    path.write_text(wide)
    codec = canbus.Codec(path)
    assert codec.counter_modulo == 8
    assert codec.decode_setpoint(codec.encode_setpoint(np.zeros(4), 9))[1] == 1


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
    decoded = DB.decode_message(CODEC.setpoint_id, CODEC.encode_setpoint(q, counter))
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


# junk goes through Any: the annotations say what is accepted, these calls test the refusal
JUNK_CODEC: Any = CODEC
FRAME_BITS: Any = canbus.frame_bits
BUS_LOAD: Any = canbus.bus_load
CODEC_CLASS: Any = canbus.Codec


@pytest.mark.parametrize(
    ("call", "argument"),
    [
        (lambda: JUNK_CODEC.encode_status(0, 0.0, fault_code=256), "fault_code"),
        (lambda: JUNK_CODEC.encode_status(0, 0.0, fault_code=-1), "fault_code"),
        (lambda: JUNK_CODEC.encode_status(-1, 0.0), "joint"),
        (lambda: JUNK_CODEC.encode_status(4, 0.0), "joint"),
        (lambda: JUNK_CODEC.encode_status(True, 0.0), "joint"),
        (lambda: JUNK_CODEC.encode_status(0, 2**1100), "angle"),
        (lambda: JUNK_CODEC.encode_status(0, "1"), "angle"),
        (lambda: JUNK_CODEC.encode_status(0, 0.0, ready=2), "ready"),
        (lambda: JUNK_CODEC.encode_status(0, 0.0, counter=1.5), "counter"),
        (lambda: JUNK_CODEC.decode_status(0x022, b"\x00"), "data"),
        (lambda: JUNK_CODEC.decode_status(0x181, bytes(5)), "frame_id"),
        (lambda: JUNK_CODEC.decode_status(0x022, "abcde"), "data"),
        (lambda: JUNK_CODEC.decode_setpoint(bytes(7)), "data"),
        (lambda: JUNK_CODEC.encode_setpoint(np.zeros(4), 1.0), "counter"),
        (lambda: JUNK_CODEC.encode_setpoint(np.zeros((2, 2, 4)), 0), "q"),
        (lambda: JUNK_CODEC.encode_request(None), "request"),
        (lambda: FRAME_BITS(math.nan), "dlc"),
        (lambda: FRAME_BITS(9), "dlc"),
        (lambda: FRAME_BITS(8, worst_case_stuffing="yes"), "worst_case_stuffing"),
        (lambda: BUS_LOAD({8: 1}, period=5e-324), "period"),
        (lambda: BUS_LOAD({8: 2**1100}), "frames_per_period"),
        (lambda: BUS_LOAD({"8": 1}), "frames_per_period"),
        (lambda: BUS_LOAD([8, 1]), "frames_per_period"),
        (lambda: BUS_LOAD({8: 1}, bitrate=math.inf), "bitrate"),
        (lambda: CODEC_CLASS(42), "dbc"),
        (lambda: CODEC_CLASS("/nonexistent.dbc"), "dbc"),
    ],
)
def test_bad_arguments_are_our_errors_naming_them(call: Any, argument: str) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        call()
    assert info.value.argument.startswith(argument)


def test_status_frames_of_wrong_joint_or_length_never_decode_as_another() -> None:
    # -1 used to index the status list from the end and encode a wrist frame
    with pytest.raises(ck.InvalidArgumentError):
        CODEC.encode_status(-1, 0.25)
    data = CODEC.encode_status(3, 0.25, counter=17, setpoint_counter=-1)
    status = CODEC.decode_status(CODEC.status_ids[3], data)
    assert (status.joint, status.counter, status.setpoint_counter) == (3, 1, 15)
    assert JUNK_CODEC.decode_status(np.int64(0x022), bytearray(data)).joint == 0
