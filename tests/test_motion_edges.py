"""Motion limits at the edges (issue 34): the shortest line, jmax with the cycloid, retarget's
huge and infinite limits, via_moves' tiny ones, check_limits' jerk."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import cukekin as ck

from .conftest import constrained_q


def _solvable(arm: ck.CucumberArm, q_start: np.ndarray, goal: np.ndarray) -> bool:
    p0 = arm.tool_position(q_start)
    points = np.linspace(p0, goal, 401)
    if not arm.reachable(points).all():
        return False
    solved = arm.ik(points, q_near=q_start)
    return bool(
        np.abs(np.diff(solved.q, axis=0)).max() < 0.05
        and np.abs(np.sin(solved.q[:, 2])).min() > 0.05
    )


def test_the_issues_line_without_a_duration_is_timed() -> None:
    # Issue 34 item 3: refused with "duration: expected at least 106.24 s, got 106.23".
    arm = ck.CucumberArm()
    q0 = arm.ik([0.60, 0.20, 0.67]).q
    move = ck.line_move(arm, q0, [0.70, 0.20, 0.67], vmax=0.01)
    assert ck.check_limits(move, arm, vmax=0.01).ok
    assert move.duration == pytest.approx(106.24, abs=0.011)


@settings(max_examples=40, deadline=None)
@given(
    constrained_q(),
    st.floats(-math.pi, math.pi),
    st.floats(-1.0, 1.0),
    st.floats(0.01, 0.15),
    st.sampled_from([0.01, 0.2, 0.5, 1.0, 3.0]),  # vmax [rad/s]
    st.sampled_from([0.05, 0.5, 2.0, 10.0]),  # amax [rad/s^2]
    st.sampled_from([0.01, 1e-3, 2e-4, 1e-4]),  # period [s]
)
def test_the_shortest_duration_works_for_every_solvable_line(
    q_start: np.ndarray,
    heading: float,
    climb: float,
    length: float,
    vmax: float,
    amax: float,
    period: float,
) -> None:
    arm = ck.CucumberArm()
    p0 = arm.tool_position(q_start)
    direction = np.array([math.cos(heading), math.sin(heading), climb])
    goal = p0 + length * direction / np.linalg.norm(direction)
    assume(_solvable(arm, q_start, goal))
    # A long line on a short period is more samples than a test should make.
    assume(length / (0.2 * vmax) / period < 2e5)
    move = ck.line_move(arm, q_start, goal, vmax=vmax, amax=amax, period=period)
    assert ck.check_limits(move, arm, vmax=vmax, amax=amax).ok


@pytest.mark.parametrize("law", ["cycloid"])
def test_a_jerk_limit_with_the_cycloid_is_refused_as_plan_cycle_does(law: str) -> None:
    # Issue 34 item 4: line_move ignored it (peak jerk 3,238x the limit), plan_cycle refused.
    arm = ck.CucumberArm()
    q0 = arm.ik([0.60, 0.20, 0.67]).q
    with pytest.raises(ck.InvalidArgumentError, match=r"^jmax.*time-optimal"):
        ck.line_move(arm, q0, [0.70, 0.20, 0.67], jmax=5.0, law=law)  # type: ignore[arg-type]
    waypoints = [ck.Waypoint("a", q=tuple(q0)), ck.Waypoint("b", position=(0.7, 0.2, 0.67))]
    with pytest.raises(ck.InvalidArgumentError, match=r"^jmax.*time-optimal"):
        ck.plan_cycle(arm, waypoints, jmax=5.0)
    # the time-optimal law honours it
    move = ck.line_move(arm, q0, [0.70, 0.20, 0.67], jmax=5.0, law="time-optimal")
    jerk = np.abs(np.diff(move.ddq, axis=0)) / np.diff(move.t)[:, None]
    assert jerk.max() <= 5.0 * (1 + 1e-6)


VMAX = np.array([1.0, 0.8, 1.2, 1.5])
AMAX = np.array([2.0, 1.5, 3.0, 4.0])
JMAX = np.array([10.0, 8.0, 20.0, 30.0])
STATE = (
    np.array([0.1, 0.2, -0.3, 0.05]),
    np.array([0.3, -0.2, 0.1, 0.0]),
    np.array([0.2, 0.1, -0.3, 0.0]),
    np.array([0.6, -0.1, 0.2, 0.4]),
)


def _retarget(
    q: np.ndarray, v: np.ndarray, a: np.ndarray, goal: np.ndarray, limits: dict[str, np.ndarray]
) -> ck.Trajectory:
    return ck.retarget(q, v, a, goal, vmax=limits["vmax"], amax=limits["amax"], jmax=limits["jmax"])


def _within(move: ck.Trajectory, vmax: object, amax: object, jmax: object) -> None:
    slack = 1 + 1e-9
    h = np.diff(move.t)[:, None]
    for values, limit in ((move.q, vmax), (move.dq, amax), (move.ddq, jmax)):
        assert (np.abs(np.diff(values, axis=0)) / h <= np.asarray(limit) * slack).all()
    assert (np.abs(move.dq) <= np.asarray(vmax) * slack).all()
    assert (np.abs(move.ddq) <= np.asarray(amax) * slack).all()


@pytest.mark.parametrize("which", ["vmax", "amax", "jmax", "all"])
@pytest.mark.parametrize("big", [1e6, 1e60, 1e70, 1e155, 1e160, 1e300, math.inf])
def test_retarget_with_huge_or_infinite_limits(which: str, big: float) -> None:
    # Issue 34 item 5: 33x amax second differences, 1 rad in one tick, 2e300 rad, or a
    # false "longer than the clock"; inf refused.
    q, v, a, goal = STATE
    given = {"vmax": VMAX, "amax": AMAX, "jmax": JMAX}
    limits = {k: (np.full(4, big) if which in (k, "all") else lim) for k, lim in given.items()}
    move = _retarget(q, v, a, goal, limits)
    np.testing.assert_array_equal(move.q[0], q)
    np.testing.assert_array_equal(move.q[-1], goal)
    np.testing.assert_array_equal(move.dq[-1], 0.0)
    assert np.isfinite(move.q).all() and np.isfinite(move.dq).all()
    _within(move, limits["vmax"], limits["amax"], limits["jmax"])
    # between the start and the goal, up to what the state carries it past them
    reach = np.abs(goal - q) + np.abs(v) * 2.0 + 1.0
    assert (np.abs(move.q - q) <= reach).all()
    # a higher limit never makes the move longer
    finite = {k: np.minimum(lim, 1e6) for k, lim in limits.items()}
    assert move.duration <= _retarget(q, v, a, goal, finite).duration + 1e-12


@settings(max_examples=60, deadline=None)
@given(
    st.integers(0, 2**31),
    st.sampled_from(["vmax", "amax", "jmax"]),
    st.floats(1.0, 300.0),
)
def test_retarget_with_one_huge_limit_keeps_every_sample_within_the_others(
    seed: int, which: str, exponent: float
) -> None:
    rng = np.random.default_rng(seed)
    v = rng.uniform(-1, 1, 4) * VMAX
    a = rng.uniform(-1, 1, 4) * AMAX
    a = np.where(np.abs(v + a * np.abs(a) / (2 * JMAX)) > VMAX, 0.0, a)
    q, goal = rng.uniform(-1, 1, 4), rng.uniform(-1.5, 1.5, 4)
    limits = {"vmax": VMAX, "amax": AMAX, "jmax": JMAX}
    limits[which] = np.full(4, 10.0**exponent)
    move = _retarget(q, v, a, goal, limits)
    np.testing.assert_array_equal(move.q[-1], goal)
    _within(move, limits["vmax"], limits["amax"], limits["jmax"])
    assert move.duration < 60.0


def test_retarget_refuses_nan_limits_naming_them() -> None:
    q, v, a, goal = STATE
    with pytest.raises(ck.InvalidArgumentError, match=r"^vmax"):
        ck.retarget(q, v, a, goal, vmax=math.nan, amax=AMAX, jmax=JMAX)


def test_via_moves_with_a_tiny_limit_names_it() -> None:
    # Issue 34 item 13: "vmax: ... none (a joint's rate unbounded)".
    with pytest.raises(ck.InvalidArgumentError, match=r"^vmax") as error:
        ck.via_moves([[0.0, 0.0], [1.0, 0.5]], vmax=1e-300, amax=1.0)
    assert "unbounded" not in str(error.value)
    assert "periods" in str(error.value)


def test_check_limits_takes_jmax() -> None:
    # Issue 35 item 9: check_limits had no jmax.
    t = np.arange(5, dtype=np.float64) * 0.1
    q = np.zeros((5, 1))
    ddq = np.array([[0.0], [1.0], [1.0], [0.0], [0.0]])  # a jerk of 10 rad/s^3
    move = ck.Trajectory(t, q, np.zeros((5, 1)), ddq)
    assert ck.check_limits(move, jmax=10.0).ok
    low = ck.check_limits(move, jmax=5.0)
    assert not low.ok
    np.testing.assert_allclose(low.jerk_ratio, np.array([2.0]))
    assert np.isnan(ck.check_limits(move, amax=2.0).jerk_ratio).all()
    with pytest.raises(ck.InvalidArgumentError, match=r"^jmax"):
        ck.check_limits(move, jmax=-1.0)
    import pickle

    again = pickle.loads(pickle.dumps(low))
    np.testing.assert_array_equal(again.jerk_ratio, low.jerk_ratio)
    assert not again.jerk_ratio.flags.writeable


def test_retarget_refuses_a_distance_past_float64() -> None:
    # Found attacking the fix: a jump of 2e308 rad in one tick with vmax = 1e300.
    with pytest.raises(ck.InvalidArgumentError, match=r"^q_goal"):
        ck.retarget([1e308, 0.0], [0.0, 0.0], [0.0, 0.0], [-1e308, 1.0], vmax=1e300, amax=1, jmax=1)


def test_retarget_never_returns_a_motion_past_its_limits(monkeypatch: pytest.MonkeyPatch) -> None:
    import cukekin.motion._retarget as module

    real = getattr(module, "stop_profiles")  # noqa: B009 - the module's own import, replaced

    def jumping(*args: object) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
        status, q, dq, ddq = real(*args)
        q = q.copy()
        q[1] += 1.0  # a kernel that jumps
        return status, q, dq, ddq

    monkeypatch.setattr(module, "stop_profiles", jumping)
    q, v, a, goal = STATE
    with pytest.raises(ck.InvalidArgumentError, match=r"^vmax"):
        ck.retarget(q, v, a, goal, vmax=VMAX, amax=AMAX, jmax=JMAX)
