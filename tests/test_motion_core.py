"""cukekin._core.motion: the compiled via-point planner and retarget kernel, called directly."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from cukekin._core import motion as core

KNOTS = np.array([[0.0, 0.8, -1.2, 0.4], [0.2, 0.7, -0.9, 0.2], [0.8, 0.45, -0.5, 0.05]])
ONES = np.ones(4)


def _plan(**kwargs: object) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    args: dict[str, object] = {
        "knots": KNOTS,
        "vmax": 0.5 * ONES,
        "amax": ONES,
        "jmax": None,
        "period": 0.01,
        "grid_points": 300,
        "max_samples": 1e7,
    }
    args.update(kwargs)
    return core.via_plan(**args)  # type: ignore[arg-type]


def test_a_plan_on_the_clock_through_the_knots() -> None:
    status, q, dq, ddq, marks = _plan()
    assert status == core.PLAN_OK
    assert q.shape == dq.shape == ddq.shape and q.shape[1] == 4
    np.testing.assert_array_equal(q[[0, -1]], KNOTS[[0, -1]])
    np.testing.assert_array_equal(dq[[0, -1]], 0.0)
    assert marks.shape == (3,) and marks[0] == 0.0
    assert marks[-1] == pytest.approx((q.shape[0] - 1) * 0.01)
    assert (np.abs(dq) <= 0.5 * (1 + 1e-9)).all() and (np.abs(ddq) <= 1 + 1e-9).all()


def test_the_statuses() -> None:
    assert _plan(max_samples=10.0)[0] == core.PLAN_TOO_LONG
    unbounded = np.full(4, math.inf)
    assert _plan(vmax=unbounded, amax=unbounded)[0] == core.PLAN_INFEASIBLE
    assert (
        _plan(knots=np.array([[0.0], [1e308], [-1e308]]), vmax=ONES[:1], amax=ONES[:1])[0]
        == core.PLAN_OVERFLOW
    )


def test_shapes_are_checked() -> None:
    with pytest.raises(ValueError, match="limits of shape"):
        _plan(vmax=ONES[:3])
    with pytest.raises(ValueError, match="every argument"):
        core.stop_profiles(ONES, ONES, ONES, ONES[:2], ONES, ONES, ONES, 0.01, 1e7)


def test_stop_profiles_start_at_the_state_and_rest_on_the_goal() -> None:
    q0, v0, a0 = np.zeros(2), np.array([0.5, -0.2]), np.array([0.3, 0.0])
    goal = np.array([1.0, -0.5])
    status, q, dq, ddq = core.stop_profiles(
        q0, v0, a0, goal, ONES[:2], 2 * ONES[:2], 10 * ONES[:2], 0.01, 1e7
    )
    assert status == core.PLAN_OK
    np.testing.assert_array_equal(q[0], q0)
    np.testing.assert_array_equal(dq[0], v0)
    np.testing.assert_array_equal(ddq[0], a0)
    np.testing.assert_array_equal(q[-1], goal)
    assert (np.abs(np.diff(ddq, axis=0)) <= 10 * 0.01 * (1 + 1e-9)).all()
    too_long = core.stop_profiles(q0, v0, a0, goal, ONES[:2], ONES[:2], ONES[:2], 0.01, 5.0)
    assert too_long[0] == core.PLAN_TOO_LONG


# A straight joint-space path q(s) = A + s (B - A), s in [0, 1], for path_plan.
A, B = np.array([0.0, 0.5]), np.array([1.2, -0.1])
GRID = np.linspace(0.0, 1.0, 201)


def _line_joints(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rows = s.shape[0]
    return A + s[:, None] * (B - A), np.tile(B - A, (rows, 1)), np.zeros((rows, 2))


def _path(**kwargs: object) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    _, q_s, q_ss = _line_joints(GRID)
    args: dict[str, object] = {
        "s": GRID,
        "q_s": q_s,
        "q_ss": q_ss,
        "vmax": 0.5 * np.ones(2),
        "amax": np.ones(2),
        "jmax": None,
        "period": 0.01,
        "max_samples": 1e7,
        "joints": _line_joints,
    }
    args.update(kwargs)
    return core.path_plan(**args)  # type: ignore[arg-type]


@pytest.mark.parametrize("jmax", [None, 4.0])
def test_a_path_plan_is_the_bang_bang_law_within_the_limits(jmax: float | None) -> None:
    status, s, q, dq, ddq = _path(jmax=None if jmax is None else np.full(2, jmax))
    assert status == core.PLAN_OK
    assert s.shape == (q.shape[0],) and s[0] == 0.0 and s[-1] == 1.0
    assert (np.diff(s) >= 0.0).all()
    np.testing.assert_allclose(q, A + s[:, None] * (B - A), rtol=0, atol=1e-15)
    assert (np.abs(dq) <= 0.5 * (1 + 1e-9)).all() and (np.abs(ddq) <= 1 + 1e-9).all()
    assert (np.abs(np.diff(q, axis=0)) <= 0.5 * 0.01 * (1 + 1e-9)).all()
    assert (np.abs(np.diff(dq, axis=0)) <= 1.0 * 0.01 * (1 + 1e-9)).all()
    # Joint 0 leads (1.2 rad): cruise at 0.5 rad/s, ramps of 0.5 s: 1.2 / 0.5 + 0.5 = 2.9 s.
    duration = (q.shape[0] - 1) * 0.01
    if jmax is None:
        assert 2.9 <= duration <= 2.9 * 1.01 + 0.01
    else:
        assert (np.abs(np.diff(ddq, axis=0)) <= jmax * 0.01 * (1 + 1e-9)).all()
        # A jerk-limited ramp takes a / j = 0.25 s longer at least, and the smoothing no more
        # than about one window of 0.25 s per ramp.
        assert 2.9 + 0.25 - 0.01 <= duration <= 2.9 + 0.6


def test_a_path_plan_passes_the_joints_errors_and_checks_their_shapes() -> None:
    def failing(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise ZeroDivisionError("from the joints")

    with pytest.raises(ZeroDivisionError, match="from the joints"):
        _path(joints=failing)
    with pytest.raises(ValueError, match=r"joints\(s\) returns"):
        _path(joints=lambda s: tuple(a[:, :1].copy() for a in _line_joints(s)))
    with pytest.raises(ValueError, match="limits of shape"):
        _path(vmax=ONES)


def test_the_path_plan_statuses() -> None:
    assert _path(max_samples=10.0)[0] == core.PLAN_TOO_LONG
    unbounded = np.full(2, math.inf)
    assert _path(vmax=unbounded, amax=unbounded)[0] == core.PLAN_INFEASIBLE


_LONG = {  # each runs for several seconds uninterrupted (8 s and 12 s on a quiet machine)
    "via_moves, a tiny jmax": "ck.via_moves(np.array([[0.0, 0.0], [0.5, -0.3], [0.9, 0.2], "
    "[0.4, 0.6], [1.0, 1.0]]), vmax=0.5, amax=1.0, jmax=1e-4)",
    "line_move's fit, a tiny jmax": "arm = ck.CucumberArm(); ck.line_move(arm, "
    "arm.ik([0.60, 0.0, 0.60]).q, [0.70, 0.20, 0.67], law='time-optimal', jmax=1e-3)",
}
_INTERRUPTED = """
import signal, sys, time, numpy as np, cukekin as ck
handled = []
def on_sigint(number, frame):
    handled.append(time.monotonic())
    raise KeyboardInterrupt
signal.signal(signal.SIGINT, on_sigint)
print("ready", flush=True)
try:
    {call}
except KeyboardInterrupt:
    print(f"interrupted {{handled[0]!r}} {{time.monotonic() - handled[0]!r}}", flush=True)
    sys.exit(3)
sys.exit(0)
"""


@pytest.mark.parametrize("name", sorted(_LONG))
def test_ctrl_c_stops_a_long_plan_promptly(name: str) -> None:
    """Issue 21: the motion core never polled for an interrupt (Ctrl-C waited for the plan)."""
    script = _INTERRUPTED.format(call=_LONG[name])
    root = Path(__file__).parents[1]
    with subprocess.Popen(
        [sys.executable, "-c", script], cwd=root, text=True, stdout=subprocess.PIPE
    ) as child:
        try:
            assert child.stdout is not None
            assert child.stdout.readline() == "ready\n"
            time.sleep(0.5)  # inside the plan by now
            sent = time.monotonic()
            child.send_signal(signal.SIGINT)
            out = child.communicate(timeout=120)[0]
        finally:
            child.kill()
    assert child.returncode == 3, out
    word, handled, raised = out.split()
    # From the signal to the handler (the core's 10 ms poll), and on to the raise. The bound
    # is generous for a loaded machine; quiet, both take a few milliseconds.
    assert word == "interrupted" and float(handled) - sent < 1.0 and float(raised) < 1.0, out
