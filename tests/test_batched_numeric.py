"""solve_ik, the one numerical IK front: the core's defaults, one error family, Ctrl-C."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin import _core
from cukekin._validate import as_transform
from tests.robots import robot_arm
from tests.sigint import interrupt_script

_OPTIONS = ("tolerance", "damping", "max_iterations", "restarts")


def test_defaults_are_the_cores_and_read_only() -> None:
    exported = {
        k[3:].lower(): getattr(_core.robot, k) for k in dir(_core.robot) if k.startswith("IK_")
    }
    assert dict(ck.IK_DEFAULTS) == exported
    assert ck.IK_DEFAULTS["max_iterations"] == 30 and ck.IK_DEFAULTS["restarts"] == 50
    fields = {f.name: f.default for f in dataclasses.fields(ck.IKOptions)}
    for name in _OPTIONS:  # None: the default, read from the core when the options are made
        assert fields[name] is None
        assert getattr(ck.IKOptions(), name) == ck.IK_DEFAULTS[name]
        assert getattr(ck.IKOptions(**{name: None}), name) == ck.IK_DEFAULTS[name]
    with pytest.raises(TypeError):
        ck.IK_DEFAULTS["restarts"] = 1  # type: ignore[index]


def test_an_unreachable_target_spends_the_default_budget(arm: ck.CucumberArm) -> None:
    # Out of reach (0.95 m from the shoulder, whose reach is 0.885 m) but inside the chain's
    # reach bound: a target beyond the bound spends nothing (test_any_urdf.py).
    solution = ck.solve_ik(arm, [[0.95, 0.0, 0.27]])
    assert solution.attempts[0] == 1 + ck.IK_DEFAULTS["restarts"]
    assert 0 < solution.iterations[0] <= solution.attempts[0] * ck.IK_DEFAULTS["max_iterations"]
    explicit = ck.solve_ik(arm, [[0.95, 0.0, 0.27]], restarts=2, max_iterations=5)
    assert explicit.attempts[0] == 3 and explicit.iterations[0] <= 15


def test_budgets_are_checked_once_in_python(arm: ck.CucumberArm) -> None:
    for name, bad in (("max_iterations", -1), ("restarts", 2**20 + 1), ("seed", -1)):
        with pytest.raises(ck.InvalidArgumentError, match=rf"^{name}: expected an integer"):
            ck.solve_ik(arm, [0.7, 0.2, 0.67], **{name: bad})  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match=r"^restarts"):
        ck.solve_ik(arm, [0.7, 0.2, 0.67], restarts=1.0)


def test_strict_failure_is_an_unreachable_target() -> None:
    ur5 = robot_arm("ur5")
    with pytest.raises(ck.UnreachableTarget) as info:  # what the quickstart catches
        ur5.ik([1.05, 0.0, 0.3], strict=True, restarts=1)  # out of reach, inside the bound
    error = info.value
    assert isinstance(error, ck.IKNotConverged)
    assert error.target == (1.05, 0.0, 0.3) and error.iterations > 0 and error.residual > 0.05
    assert "did not converge" in str(error) and "(1.05, 0.0, 0.3)" in str(error)
    with pytest.raises(ck.UnreachableTarget) as beyond:  # beyond the bound: no iteration
        ur5.ik([5.0, 0.0, 0.0], strict=True, restarts=1)
    assert isinstance(beyond.value, ck.IKNotConverged) and beyond.value.residual > 3.0


def test_non_finite_is_a_status_of_targets_and_an_error_of_seeds(arm: ck.CucumberArm) -> None:
    solution = ck.solve_ik(arm, [[np.nan, 0.0, 0.5], [0.7, 0.2, 0.67]])
    assert solution.status.tolist()[0] == ck.IKStatus.NON_FINITE and solution.ok.tolist()[1]
    with pytest.raises(ck.NonFiniteError, match=r"^q_near"):
        ck.solve_ik(arm, [0.7, 0.2, 0.67], q_near=[np.nan, 0.0, 0.0, 0.0])


def test_a_cost_never_finite_gives_the_same_status_alone_and_in_a_batch() -> None:
    """Issue 24 rel 4: q_best was read uninitialised when no start had a finite cost."""
    panda = robot_arm("panda")
    far = [1e200, 1e200, 1e200]
    alone = ck.solve_ik(panda, [far], restarts=1, max_iterations=3)
    batch = ck.solve_ik(panda, [far, [0.3, 0.1, 0.5], far], restarts=1, max_iterations=3)
    assert alone.status[0] == batch.status[0] == batch.status[2]
    assert alone.status[0] in (ck.IKStatus.OUT_OF_REACH, ck.IKStatus.JOINT_LIMIT)
    assert np.isnan(alone.q).all()


@settings(max_examples=15, deadline=None)
@given(
    row=st.integers(0, 5),
    seed=st.integers(0, 2**64 - 1),
    q=st.lists(st.floats(-1.2, 1.2), min_size=6, max_size=6),
)
def test_a_target_gets_the_same_answer_alone_and_at_any_row(
    row: int, seed: int, q: list[float]
) -> None:
    """Issue 24 (from outside): the random starts hung on (seed, row), so batch != single."""
    ur5 = robot_arm("ur5")
    target = np.asarray(ur5.fk(np.array(q)))[:3, 3]
    # A tight budget per start: the answer comes from the random starts.
    options = {"max_iterations": 2, "restarts": 6, "seed": seed}
    alone = ck.solve_ik(ur5, target, **options)  # type: ignore[arg-type]
    others = np.array([[0.3, 0.2, 0.4], [5.0, 0.0, 0.0], [0.1, -0.4, 0.3]] * 2)
    batch = ck.solve_ik(ur5, np.insert(others, row, target, axis=0), **options)  # type: ignore[arg-type]
    assert batch.status[row] == alone.status
    assert batch.attempts[row] == alone.attempts and batch.iterations[row] == alone.iterations
    np.testing.assert_array_equal(batch.q[row], alone.q)  # the same bits (NaN where not OK)


def test_one_rotation_tolerance_for_poses() -> None:
    ur5 = robot_arm("ur5")
    pose = np.array(ur5.fk(np.full(6, 0.4)))
    off = pose.copy()
    off[:3, :3] *= 1.0 + 1e-10  # accepted by the old 1e-9 of the batch check only
    with pytest.raises(ck.InvalidArgumentError, match=r"^target: expected a proper rotation"):
        ck.solve_ik(ur5, off)
    with pytest.raises(ck.InvalidArgumentError, match=r"^transform: expected a proper rotation"):
        as_transform(off, "transform")
    assert ck.solve_ik(ur5, pose).all_ok
    close = pose.copy()
    close[:3, :3] *= 1.0 + 1e-14  # rounding: both accept it
    assert ck.solve_ik(ur5, close).all_ok and as_transform(close, "transform").shape == (4, 4)


def test_numeric_ik_is_a_deprecated_alias(arm: ck.CucumberArm) -> None:
    with pytest.warns(DeprecationWarning, match="solve_ik"):
        result = ck.numeric_ik(arm.model, [0.7, 0.2, 0.67], "tool")
    assert result.converged
    same = ck.solve_ik(arm, [0.7, 0.2, 0.67])
    np.testing.assert_array_equal(result.q, same.q)  # one set of defaults


_SPIN = """
import signal, sys, time, numpy as np, cukekin as ck
from tests.robots import robot_arm
arm = robot_arm("ur5")
targets = np.tile([1.05, 0.0, 0.3], ({rows}, 1))  # out of reach, inside the reach bound
handled = []
def on_sigint(number, frame):
    handled.append(time.monotonic())  # the kernel's poll ran Python's handler
    raise KeyboardInterrupt
signal.signal(signal.SIGINT, on_sigint)
print("ready", flush=True)
try:
    ck.solve_ik(arm, targets, restarts=2**20)
except KeyboardInterrupt:
    print(f"interrupted {{time.monotonic() - handled[0]:.3f}}", flush=True)
    sys.exit(3)
sys.exit(0)
"""


@pytest.mark.parametrize("rows", [1, 64])
def test_ctrl_c_stops_a_batch_promptly(rows: int) -> None:
    """Issue 24 rel 8: the kernel never looked for an interrupt (2**20 restarts ran on)."""
    code, out, err, _ = interrupt_script(_SPIN.format(rows=rows))
    assert code == 3, err
    # From the handler (run by the kernel's poll) to the raise: the other threads stop
    # within their current start.
    assert out.startswith("interrupted") and float(out.split()[1]) < 2.0, out
