"""retarget: from a moving state to rest at a new goal, jerk-limited, as fast as Ruckig."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck

PERIOD = 0.01
VMAX = np.array([1.0, 0.8, 1.2, 1.5])
AMAX = np.array([2.0, 1.5, 3.0, 4.0])
JMAX = np.array([10.0, 8.0, 20.0, 30.0])


def _state(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A state inside the limits from which vmax can be kept, and a goal."""
    rng = np.random.default_rng(seed)
    v = rng.uniform(-1, 1, 4) * VMAX
    a = rng.uniform(-1, 1, 4) * AMAX
    reach = v + a * np.abs(a) / (2 * JMAX)
    a = np.where(np.abs(reach) > VMAX, 0.0, a)
    return rng.uniform(-1, 1, 4), v, a, rng.uniform(-1.5, 1.5, 4)


def _checked(move: ck.Trajectory) -> None:
    slack = 1 + 1e-9
    assert (np.abs(move.dq) <= VMAX * slack).all()
    assert (np.abs(move.ddq) <= AMAX * slack).all()
    assert (np.abs(np.diff(move.q, axis=0)) <= VMAX * PERIOD * slack).all()
    assert (np.abs(np.diff(move.dq, axis=0)) <= AMAX * PERIOD * slack).all()
    assert (np.abs(np.diff(move.ddq, axis=0)) <= JMAX * PERIOD * slack).all()


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31))
def test_starts_at_the_state_ends_at_rest_within_limits(seed: int) -> None:
    q, v, a, goal = _state(seed)
    move = ck.retarget(q, v, a, goal, vmax=VMAX, amax=AMAX, jmax=JMAX)
    np.testing.assert_array_equal(move.q[0], q)
    np.testing.assert_array_equal(move.dq[0], v)
    np.testing.assert_array_equal(move.ddq[0], a)
    np.testing.assert_array_equal(move.q[-1], goal)
    np.testing.assert_array_equal(move.dq[-1], 0.0)
    np.testing.assert_array_equal(move.ddq[-1], 0.0)
    # the samples before the last are the continuous profile: the last step is small
    assert np.abs(move.q[-2] - goal).max() <= VMAX.max() * PERIOD
    _checked(move)


@pytest.mark.parametrize("seed", range(25))
def test_within_one_percent_of_ruckig(seed: int) -> None:
    ruckig = pytest.importorskip("ruckig")
    q, v, a, goal = _state(seed)
    inp = ruckig.InputParameter(4)
    inp.current_position, inp.current_velocity = q.tolist(), v.tolist()
    inp.current_acceleration, inp.target_position = a.tolist(), goal.tolist()
    inp.target_velocity = inp.target_acceleration = [0.0] * 4
    inp.max_velocity, inp.max_acceleration = VMAX.tolist(), AMAX.tolist()
    inp.max_jerk = JMAX.tolist()
    trajectory = ruckig.Trajectory(4)
    assert ruckig.Ruckig(4).calculate(inp, trajectory) in (
        ruckig.Result.Working,
        ruckig.Result.Finished,
    )
    on_clock = math.ceil(trajectory.duration / PERIOD - 1e-9) * PERIOD
    move = ck.retarget(q, v, a, goal, vmax=VMAX, amax=AMAX, jmax=JMAX)
    assert move.duration <= 1.01 * on_clock + 1e-12


def test_at_rest_on_the_goal_already() -> None:
    q = np.array([0.1, 0.2, -0.3, 0.0])
    move = ck.retarget(q, np.zeros(4), np.zeros(4), q, vmax=1.0, amax=1.0, jmax=1.0)
    np.testing.assert_array_equal(move.q, [q, q])
    assert move.duration == PERIOD


def test_a_braking_joint_overshoots_and_comes_back() -> None:
    # 1 rad/s towards a goal 0.05 rad ahead: it cannot stop there, so it passes and returns
    move = ck.retarget([0.0], [1.0], [0.0], [0.05], vmax=1.0, amax=2.0, jmax=20.0)
    assert move.q[:, 0].max() > 0.05
    assert move.q[-1, 0] == 0.05


@pytest.mark.parametrize(
    ("kwargs", "argument", "error"),
    [
        ({"q": [0.0, 0.0]}, "dq", ck.ShapeError),
        ({"q_goal": [[0.0]]}, "q_goal", ck.ShapeError),
        ({"dq": [2.0]}, "dq", ck.InvalidArgumentError),
        ({"ddq": [5.0]}, "ddq", ck.InvalidArgumentError),
        ({"dq": [0.9], "ddq": [1.9]}, "ddq", ck.InvalidArgumentError),  # cannot keep vmax
        ({"jmax": 0.0}, "jmax", ck.InvalidArgumentError),
        ({"jmax": -1.0}, "jmax", ck.InvalidArgumentError),
        ({"vmax": [1.0, 2.0]}, "vmax", ck.ShapeError),
        ({"amax": math.nan}, "amax", ck.InvalidArgumentError),  # inf is "no limit"
        ({"q": [math.nan]}, "q", ck.NonFiniteError),
        ({"period": 0.0}, "period", ck.InvalidArgumentError),
    ],
)
def test_errors_name_the_argument(kwargs: dict[str, object], argument: str, error: type) -> None:
    args: dict[str, object] = {
        "q": [0.0],
        "dq": [0.0],
        "ddq": [0.0],
        "q_goal": [1.0],
        "vmax": 1.0,
        "amax": 2.0,
        "jmax": 4.0,
    }
    args.update(kwargs)
    with pytest.raises(error) as info:
        ck.retarget(**args)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"q_goal": [1e12]}, "q_goal"),
        ({"period": 1e-9}, "period"),
        ({"vmax": 1e-9, "amax": 1e-9, "jmax": 1e-12}, "vmax"),
    ],
)
def test_a_motion_too_long_for_the_clock_names_the_cause(
    kwargs: dict[str, object], argument: str
) -> None:
    args: dict[str, object] = {
        "q": [0.0],
        "dq": [0.0],
        "ddq": [0.0],
        "q_goal": [1.0],
        "vmax": 1.0,
        "amax": 2.0,
        "jmax": 4.0,
    }
    args.update(kwargs)
    with pytest.raises(ck.InvalidArgumentError, match="periods") as info:
        ck.retarget(**args)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)


def test_the_joints_arrive_together() -> None:
    # Ruckig's time synchronisation: each joint is timed to the slowest one's arrival (a lower
    # cruise), so none waits at its goal while the others move.
    q, v, a = [0.0, 0.5, -0.8, 0.1], [0.6, -0.3, 0.5, 0.0], [1.0, 0.5, -1.5, 2.0]
    move = ck.retarget(q, v, a, [0.8, 0.9, -0.3, -0.4], vmax=VMAX, amax=AMAX, jmax=JMAX)
    still = np.isclose(move.q, move.q[-1], rtol=0.0, atol=1e-12) & (move.dq == 0.0)
    arrivals = [int(np.argmax(still[:, j])) for j in range(4)]
    assert arrivals == [move.n_samples - 1] * 4
    _checked(move)
