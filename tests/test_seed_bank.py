"""The numerical IK's seed bank (IKOptions.seed_bank, src/core/pinocchio/seed_bank.hpp).

The bank changes where the starts begin, never what a result means: every ok row
meets the tolerance inside the limits, the statuses keep their meaning, and a
target's answer is a function of (seed, bank size, the target) alone.
"""

from __future__ import annotations

import os

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from tests.robots import robot_arm


@pytest.fixture(scope="module", params=["ur5", "panda"])
def arm(request: pytest.FixtureRequest) -> ck.Arm:
    return robot_arm(request.param)


def _goals(arm: ck.Arm, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.asarray(arm.fk(rng.uniform(arm.lower, arm.upper, (count, arm.n))))


def _pose_error(arm: ck.Arm, q: np.ndarray, goal: np.ndarray) -> np.ndarray:
    reached = np.asarray(arm.fk(q))
    position = np.linalg.norm(reached[:, :3, 3] - goal[:, :3, 3], axis=-1)
    relative = np.swapaxes(goal[:, :3, :3], -1, -2) @ reached[:, :3, :3]
    cos = (np.trace(relative, axis1=-2, axis2=-1) - 1.0) / 2.0
    skew = relative - np.swapaxes(relative, -1, -2)
    sin = 0.5 * np.linalg.norm([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=0)
    angle: np.ndarray = np.arctan2(sin, cos)  # atan2: exact near 0, unlike acos
    error: np.ndarray = np.maximum(position, angle)
    return error


def _check_ok_rows(arm: ck.Arm, solution: ck.IKSolution, goal: np.ndarray) -> None:
    ok = np.asarray(solution.ok)
    q = np.asarray(solution.q)
    assert np.isfinite(q[ok]).all() and np.isnan(q[~ok]).all()
    assert arm.within_limits(q[ok]).all()
    assert (_pose_error(arm, q[ok], goal[ok]) < 1e-9).all()


def test_the_bank_is_on_by_default_and_can_be_sized_or_turned_off() -> None:
    assert ck.IK_DEFAULTS["seed_bank"] == ck.IKOptions().seed_bank > 0
    assert ck.IKOptions(seed_bank=0).seed_bank == 0
    assert ck.IKOptions(seed_bank=100).core(True).seed_bank == 100
    assert "seed_bank=100" in repr(ck.IKOptions(seed_bank=100))


@pytest.mark.parametrize("bad", [-1, 2**18 + 1, 1.5, "many", True])
def test_a_bad_bank_size_is_refused_naming_it(bad: object) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="seed_bank"):
        ck.IKOptions(seed_bank=bad)


def test_bank_starts_solve_with_fewer_iterations(arm: ck.Arm) -> None:
    goal = _goals(arm, 300, 11)
    banked = arm.ik(goal)
    plain = arm.ik(goal, seed_bank=0)
    _check_ok_rows(arm, banked, goal)
    _check_ok_rows(arm, plain, goal)
    assert banked.ok.mean() >= plain.ok.mean() - 0.005
    # About half the iterations on both arms (docs/performance.md); 0.8 leaves room.
    assert banked.iterations.mean() < 0.8 * plain.iterations.mean()


def test_without_a_bank_the_first_start_is_the_neutral_configuration(arm: ck.Arm) -> None:
    q0 = np.clip(pin.neutral(arm.model), arm.lower, arm.upper)
    goal = np.asarray(arm.fk(q0))[None]
    solution = arm.ik(goal, seed_bank=0)
    assert solution.iterations[0] == 0 and solution.attempts[0] == 1  # already there


def test_the_caller_seed_comes_first(arm: ck.Arm) -> None:
    q = np.random.default_rng(3).uniform(arm.lower, arm.upper, (5, arm.n))
    goal = np.asarray(arm.fk(q))
    solution = arm.ik(goal, q_near=q)
    assert (solution.iterations == 0).all() and (solution.attempts == 1).all()


def test_one_start_is_the_banks_nearest(arm: ck.Arm) -> None:
    goal = _goals(arm, 50, 5)
    solution = arm.ik(goal, restarts=0)
    assert (solution.attempts == 1).all()
    _check_ok_rows(arm, solution, goal)
    assert solution.ok.mean() > 0.5  # a near start mostly converges alone


def test_same_seed_same_bits_alone_in_a_batch_and_on_one_thread(
    arm: ck.Arm, monkeypatch: pytest.MonkeyPatch
) -> None:
    goal = _goals(arm, 64, 7)
    batch = arm.ik(goal, seed=5)
    np.testing.assert_array_equal(arm.ik(goal, seed=5).q, batch.q)
    for row in (0, 31, 63):
        one = arm.ik(goal[row : row + 1], seed=5)
        np.testing.assert_array_equal(one.q[0], batch.q[row])
        assert one.iterations[0] == batch.iterations[row]
    monkeypatch.setenv("CUKEKIN_NUM_THREADS", "1")
    single = arm.ik(goal, seed=5)
    np.testing.assert_array_equal(single.q, batch.q)
    np.testing.assert_array_equal(single.iterations, batch.iterations)


def test_a_fresh_arm_builds_the_same_bank(arm: ck.Arm) -> None:
    goal = _goals(arm, 20, 8)
    name = "ur5" if arm.n == 6 else "panda"
    fresh = robot_arm(name)  # a new Robot: its bank is built again
    np.testing.assert_array_equal(fresh.ik(goal).q, arm.ik(goal).q)
    np.testing.assert_array_equal(fresh.ik(goal).iterations, arm.ik(goal).iterations)


@pytest.mark.parametrize("size", [1, 2, 17, 1000])
def test_any_bank_size_gives_valid_results(arm: ck.Arm, size: int) -> None:
    goal = _goals(arm, 30, 9)
    solution = arm.ik(goal, seed_bank=size)
    _check_ok_rows(arm, solution, goal)
    assert solution.ok.mean() > 0.9


def test_seeds_and_sizes_get_their_own_banks(arm: ck.Arm) -> None:
    goal = _goals(arm, 40, 10)
    for seed in range(10):  # more than the banks an arm keeps (8)
        solution = arm.ik(goal, seed=seed, seed_bank=500 + seed)
        _check_ok_rows(arm, solution, goal)
        again = arm.ik(goal, seed=seed, seed_bank=500 + seed)
        np.testing.assert_array_equal(again.q, solution.q)


def test_unreachable_targets_spend_their_budget_and_report(arm: ck.Arm) -> None:
    goal = _goals(arm, 10, 12)
    far = goal[:, :3, 3] * 10.0
    solution = arm.ik(far, max_iterations=30, restarts=20)
    assert not np.asarray(solution.ok).any()
    assert np.isnan(np.asarray(solution.q)).all()
    assert (solution.iterations <= 30 * 21).all() and (solution.attempts <= 21).all()
    assert set(np.asarray(solution.status).tolist()) <= {
        int(ck.IKStatus.OUT_OF_REACH),
        int(ck.IKStatus.JOINT_LIMIT),
    }


def test_targets_with_joints_on_their_limits(arm: ck.Arm) -> None:
    rng = np.random.default_rng(13)
    q = rng.uniform(arm.lower, arm.upper, (40, arm.n))
    q[:, ::2] = np.where(rng.random((40, q[:, ::2].shape[1])) < 0.5, arm.lower[::2], arm.upper[::2])
    goal = np.asarray(arm.fk(q))
    solution = arm.ik(goal)
    _check_ok_rows(arm, solution, goal)
    assert solution.ok.mean() > 0.9


def test_position_targets_and_masked_rotation(arm: ck.Arm) -> None:
    goal = _goals(arm, 40, 14)
    points = goal[:, :3, 3].copy()
    solution = arm.ik(points)
    assert solution.all_ok
    reached = np.asarray(arm.fk(np.asarray(solution.q)))[:, :3, 3]
    assert np.abs(reached - points).max() < 1e-9
    # The tool's own z free: the bank's metric leaves the columns that z turns.
    masked = arm.ik(goal, weights=[1, 1, 1, 1, 1, 0])
    assert masked.ok.mean() > 0.9
    q = np.asarray(masked.q)[np.asarray(masked.ok)]
    reached_pose = np.asarray(arm.fk(q))
    kept = goal[np.asarray(masked.ok)]
    assert np.abs(reached_pose[:, :3, 3] - kept[:, :3, 3]).max() < 1e-9
    assert np.abs(reached_pose[:, :3, 2] - kept[:, :3, 2]).max() < 1e-9


def test_non_finite_rows_beside_banked_ones(arm: ck.Arm) -> None:
    goal = _goals(arm, 4, 15)
    goal[1, 0, 3] = np.nan
    goal[2, 1, 3] = np.inf
    solution = arm.ik(goal)
    status = np.asarray(solution.status)
    assert status[1] == ck.IKStatus.NON_FINITE and status[2] == ck.IKStatus.NON_FINITE
    assert status[0] == ck.IKStatus.OK and status[3] == ck.IKStatus.OK


def test_the_cucumber_arm_numeric_ik_uses_a_bank() -> None:
    arm = ck.Arm(ck.CucumberArm().dh)
    q = np.radians([[15.95, 55.82, -33.48, -22.34], [0.0, 30.0, -30.0, 0.0]])
    points = np.asarray(arm.fk(q))[:, :3, 3]
    for size in (0, 64, 16384):
        solution = ck.solve_ik(arm, points, seed_bank=size)
        assert solution.all_ok
        assert arm.within_limits(np.asarray(solution.q)).all()


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**64 - 1), st.integers(1, 3000))
def test_any_seed_and_size_keep_the_result_contract(seed: int, size: int) -> None:
    arm = robot_arm("ur5")
    goal = _goals(arm, 6, seed % 1000)
    solution = arm.ik(goal, seed=seed, seed_bank=size, restarts=5)
    _check_ok_rows(arm, solution, goal)


def test_threads_racing_to_build_a_bank_get_the_same_bits() -> None:
    import threading

    arm = robot_arm("ur5")  # a fresh Robot: no bank yet
    goal = _goals(arm, 200, 16)
    results: list[np.ndarray] = []
    lock = threading.Lock()

    def solve() -> None:
        q = np.asarray(arm.ik(goal, seed=3, seed_bank=3000).q)
        with lock:
            results.append(q)

    threads = [threading.Thread(target=solve) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(results) == 4
    for q in results[1:]:
        np.testing.assert_array_equal(q, results[0])


def test_a_planar_arm_gives_its_flat_bank_a_grid() -> None:
    def link(name: str) -> str:
        return f'<link name="{name}"/>'

    def joint(name: str, parent: str, child: str, x: float) -> str:
        return (
            f'<joint name="{name}" type="revolute"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>'
            '<limit lower="-2.5" upper="2.5" effort="1" velocity="1"/></joint>'
        )

    urdf = (
        '<robot name="planar">'
        + "".join(link(n) for n in ("base", "a", "b", "tool"))
        + joint("j1", "base", "a", 0.0)
        + joint("j2", "a", "b", 0.4)
        + '<joint name="fix" type="fixed"><parent link="b"/><child link="tool"/>'
        '<origin xyz="0.3 0 0"/></joint></robot>'
    )
    arm = ck.Arm.from_urdf(urdf, tool_frame="tool")
    q = np.random.default_rng(17).uniform(arm.lower, arm.upper, (50, arm.n))
    points = np.asarray(arm.fk(q))[:, :3, 3]
    solution = arm.ik(points)
    assert solution.all_ok
    reached = np.asarray(arm.fk(np.asarray(solution.q)))[:, :3, 3]
    assert np.abs(reached - points).max() < 1e-9
    off_plane = points + np.array([0.0, 0.0, 0.5])  # out of its plane: never OK
    missed = arm.ik(off_plane, restarts=3)
    assert not np.asarray(missed.ok).any()


def _child_says(script: str) -> list[str]:
    """The words a fresh interpreter running ``script`` (from the repository) prints."""
    import subprocess
    import sys
    from pathlib import Path

    child = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        cwd=Path(__file__).parents[1],
        env=dict(os.environ),
        timeout=120,
        check=False,
    )
    assert child.returncode == 0, (child.stdout, child.stderr)
    return child.stdout.split()


_CTRL_C_WHILE_BUILDING = """
import os, signal, threading, time
import numpy as np
from tests.robots import robot_arm

signal.signal(signal.SIGINT, signal.default_int_handler)
arm = robot_arm("ur5")
goal = arm.fk(np.zeros(6))[None]
start = time.monotonic()
robot_arm("ur5").ik(goal, seed_bank=2**18)  # how long a whole build takes here
whole = time.monotonic() - start
sent = []
def fire():
    sent.append(time.monotonic())
    os.kill(os.getpid(), signal.SIGINT)
threading.Timer(whole / 4, fire).start()
try:
    arm.ik(goal, seed_bank=2**18)
    late = -1.0
except KeyboardInterrupt:
    late = time.monotonic() - sent[0]
after = arm.ik(goal, seed_bank=2**18)  # built again, whole: not the stopped one
fresh = robot_arm("ur5").ik(goal, seed_bank=2**18)
same = bool(np.array_equal(after.q, fresh.q))
print(late, whole, same, flush=True)
"""


def test_ctrl_c_stops_building_a_large_bank_and_keeps_nothing() -> None:
    late, whole, same = _child_says(_CTRL_C_WHILE_BUILDING)
    assert same == "True"
    # From the signal to the raise: the 10 ms poll and 4096 entries' sampling, on a quiet
    # machine; a loaded one (CI beside other jobs) delays the timer thread and the wake-up
    # (0.25 s of a 0.45 s build was seen at load 4-8). A call that went on to the end
    # would raise ~0.75 of a build after the signal (sent at a quarter of one).
    assert 0.0 <= float(late) < max(0.15, 0.6 * float(whole)), (late, whole)


_NO_BANK_WHEN_SEEDED = """
import os
import numpy as np
from tests.robots import robot_arm

def resident_mb():  # now, not the peak: a kept bank stays resident
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20

arm = robot_arm("ur5")
q = np.random.default_rng(18).uniform(arm.lower, arm.upper, (3, arm.n))
goal = arm.fk(q)
arm.ik(goal, q_near=q, restarts=0, seed_bank=0)
before = resident_mb()
seeded = arm.ik(goal, q_near=q, restarts=0, seed_bank=2**18)
after_seeded = resident_mb()
arm.ik(goal, q_near=q, restarts=1, seed_bank=2**18)  # a restart may take a bank start
after_restart = resident_mb()
print(after_seeded - before, after_restart - after_seeded, bool(seeded.all_ok), flush=True)
"""


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="reads Linux's /proc")
def test_seeded_calls_without_restarts_build_no_bank() -> None:
    """A tracking loop's call (q_near, no restarts) never pays for a bank it cannot use."""
    seeded, restarted, ok = _child_says(_NO_BANK_WHEN_SEEDED)
    assert ok == "True"
    # A bank of 2**18 entries keeps 2**18 * (6 + 12) * 8 bytes (38 MB) and its grid
    # resident; the seeded call adds nothing of the sort, the call with a restart does.
    assert float(seeded) < 10.0, (seeded, restarted)
    assert float(restarted) > 30.0, (seeded, restarted)


def _chain_urdf(count: int) -> str:
    """A chain of ``count`` revolute joints about z, 0.1 m apart."""
    links = "".join(f'<link name="l{k}"/>' for k in range(count + 1))
    joints = "".join(
        f'<joint name="j{k}" type="revolute"><parent link="l{k}"/><child link="l{k + 1}"/>'
        f'<origin xyz="0 0.1 0" rpy="0.3 0 0"/><axis xyz="0 0 1"/>'
        f'<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>'
        for k in range(count)
    )
    return f'<robot name="long">{links}{joints}</robot>'


@pytest.mark.parametrize("joints", [6, 50, 128])
def test_a_bank_keeps_its_byte_cap(joints: int) -> None:
    """A bank of more than MAX_SEED_BANK_BYTES on the arm is refused, naming seed_bank; the
    most it allows is accepted. The grid's SEED_BANK_GRID_BYTES count too: on 50 joints an
    entry takes 512 bytes, 2**26 / 512 = 131072 entries filled the cap exactly, and the
    grid's last 8 bytes went past it."""
    from cukekin.model._ik_options import (
        MAX_SEED_BANK,
        MAX_SEED_BANK_BYTES,
        SEED_BANK_GRID_BYTES,
        seed_bank_entry_bytes,
    )

    arm = ck.Arm.from_urdf(_chain_urdf(joints), tool_frame=f"l{joints}")
    entry = seed_bank_entry_bytes(arm.n)
    most = min(MAX_SEED_BANK, (MAX_SEED_BANK_BYTES - SEED_BANK_GRID_BYTES) // entry)
    assert most * entry + SEED_BANK_GRID_BYTES <= MAX_SEED_BANK_BYTES
    assert (most + 1) * entry + SEED_BANK_GRID_BYTES > MAX_SEED_BANK_BYTES or most == MAX_SEED_BANK
    ck.NumericIK(arm, ck.IKOptions(seed_bank=most))
    if most < MAX_SEED_BANK:
        with pytest.raises(ck.InvalidArgumentError, match="seed_bank") as caught:
            ck.NumericIK(arm, ck.IKOptions(seed_bank=most + 1))
        assert caught.value.argument == "seed_bank"
        with pytest.raises(ck.InvalidArgumentError, match="seed_bank"):
            arm.ik(arm.fk(np.zeros(arm.n)), seed_bank=most + 1)
    else:  # a short chain: every size up to MAX_SEED_BANK fits; a position target solves
        assert arm.ik(arm.fk(np.full(arm.n, 0.3))[:3, 3], seed_bank=64).all_ok
