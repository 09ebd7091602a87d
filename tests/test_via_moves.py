"""Via-moves: through every waypoint on a tick, at rest only at the ends, C2 and within limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cukekin as ck

PERIOD = 0.01
WAYPOINTS = hnp.arrays(
    np.float64,
    st.tuples(st.integers(2, 7), st.integers(1, 6)),
    elements=st.floats(-1.5, 1.5),
)


def _stop_at_every_point(waypoints: np.ndarray, vmax: float, amax: float) -> float:
    """The cycle time of cycloids at rest at every waypoint, each on whole periods."""
    durations = ck.min_duration(waypoints[:-1], waypoints[1:], vmax, amax)
    return float(sum(max(1, math.ceil(float(T) / PERIOD - 1e-9)) * PERIOD for T in durations))


@settings(max_examples=40)
@given(WAYPOINTS, st.floats(0.2, 2.0), st.floats(0.5, 4.0))
def test_through_the_waypoints_continuous_within_limits(
    waypoints: np.ndarray, vmax: float, amax: float
) -> None:
    move = ck.via_moves(waypoints, vmax=vmax, amax=amax)
    distinct = waypoints[np.concatenate([[True], np.any(np.diff(waypoints, axis=0) != 0, axis=1)])]
    assert move.waypoint_times is not None
    ticks = np.rint(move.waypoint_times / PERIOD).astype(int)
    if distinct.shape[0] >= 2:
        np.testing.assert_array_equal(move.q[ticks], distinct)
    np.testing.assert_array_equal(move.dq[[0, -1]], 0.0)
    np.testing.assert_array_equal(move.ddq[[0, -1]], 0.0)
    check = ck.check_limits(move, vmax=vmax, amax=amax)
    assert check.ok
    # dq continuous at every sample: no step larger than the acceleration limit allows
    assert (np.abs(np.diff(move.dq, axis=0)) <= amax * PERIOD * (1 + 1e-4)).all()
    assert (np.abs(np.diff(move.q, axis=0)) <= vmax * PERIOD * (1 + 1e-4)).all()
    # the velocities are the derivative of the samples
    if move.n_samples > 4:
        fd = np.gradient(move.q, move.t, axis=0)
        assert np.abs(fd - move.dq).max() <= 0.02 * vmax + 1e-12


def test_no_stop_inside_where_joints_keep_going() -> None:
    sweep = np.array(
        [
            [0.0, 0.8, -1.2, 0.4],
            [0.2, 0.7, -0.9, 0.2],
            [0.4, 0.6, -0.7, 0.1],
            [0.6, 0.5, -0.6, 0.1],
            [0.8, 0.45, -0.5, 0.05],
        ]
    )
    move = ck.via_moves(sweep, vmax=0.5, amax=1.0)
    assert move.waypoint_times is not None
    inner = np.rint(move.waypoint_times[1:-1] / PERIOD).astype(int)
    assert (np.abs(move.dq[inner, 0]) > 0.1).all()  # the waist never stops
    assert move.duration <= 0.75 * _stop_at_every_point(sweep, 0.5, 1.0)


def test_a_joint_that_turns_back_stops_there() -> None:
    out_and_back = np.array([[0.0, 0.0], [1.0, 0.5], [0.0, 1.0]])
    move = ck.via_moves(out_and_back, vmax=1.0, amax=2.0)
    assert move.waypoint_times is not None
    k = round(move.waypoint_times[1] / PERIOD)
    assert move.dq[k, 0] == 0.0 and move.dq[k, 1] > 0.0
    assert move.q[:, 0].max() == 1.0  # never past the waypoint


def test_names_and_a_single_segment() -> None:
    move = ck.via_moves([[0.0], [1.0]], vmax=1.0, amax=1.0, joint_names=("lift",))
    assert move.joint_names == ("lift",) and move.q[-1, 0] == 1.0
    # the rest-to-rest quintic: peak velocity 1.875 delta / T at the binding limit
    peak = move.peak_velocity()[0]
    assert peak == pytest.approx(1.875 / move.duration, rel=1e-3)


@pytest.mark.parametrize(
    ("kwargs", "argument", "error"),
    [
        ({"waypoints": [[0.0, 1.0]]}, "waypoints", ck.ShapeError),
        ({"waypoints": [0.0, 1.0]}, "waypoints", ck.ShapeError),
        ({"waypoints": [[0.0], [math.nan]]}, "waypoints", ck.NonFiniteError),
        ({"vmax": 0.0}, "vmax", ck.InvalidArgumentError),
        ({"vmax": 1e-320}, "vmax", ck.InvalidArgumentError),
        ({"amax": [1.0, 2.0, 3.0]}, "amax", ck.ShapeError),
        ({"amax": "fast"}, "amax", ck.InvalidArgumentError),
        ({"period": -0.01}, "period", ck.InvalidArgumentError),
        ({"joint_names": ("a", "a")}, "joint_names", ck.InvalidArgumentError),
    ],
)
def test_errors_name_the_argument(kwargs: dict[str, object], argument: str, error: type) -> None:
    args: dict[str, object] = {"waypoints": [[0.0, 0.0], [1.0, 0.5]], "vmax": 1.0, "amax": 1.0}
    args.update(kwargs)
    waypoints = args.pop("waypoints")
    with pytest.raises(error) as info:
        ck.via_moves(waypoints, **args)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)
