"""Review rev-ik5: the numerical IK's statuses and starts, against Pinocchio's own FK.

Each test names the defect it pins (a wrong answer before the fix) or the attack that held.
"""

from __future__ import annotations

import ctypes
import mmap
import sys
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from tests.robots import robot_arm


def _options(arm: ck.Arm, path: str) -> dict[str, Any]:
    """The options that take `path`: the chain solver, or (a zero equality row, which changes
    no error and no step) Pinocchio's (solve_one)."""
    if path == "pinocchio":
        return {"equality": (np.zeros((1, arm.n)), np.zeros(1))}
    return {}


@pytest.mark.parametrize("path", ["chain", "pinocchio"])
def test_a_joint_that_does_not_carry_the_frame_never_decides_the_status(path: str) -> None:
    """Defect: a Panda's finger (q[7], not on panda_hand's chain) at its lower limit of 0
    (the neutral configuration's value) made unreached targets JOINT_LIMIT instead of
    OUT_OF_REACH: final_status read every bounded joint of the model. The status of a target
    must not depend on the q_near of a joint that cannot move the frame."""
    arm = robot_arm("panda")
    rng = np.random.default_rng(0)
    goal = np.array(arm.fk(rng.uniform(arm.lower, arm.upper, (120, arm.n))))
    goal[:, :3, 3] *= 1.6  # mostly beyond the arm's reach, many inside its reach bound
    middle = np.tile((arm.lower + arm.upper) / 2, (len(goal), 1))
    on_limit, inside = middle.copy(), middle.copy()
    on_limit[:, 7] = arm.lower[7]
    inside[:, 7] = 0.5 * (arm.lower[7] + arm.upper[7])
    options = _options(arm, path)
    a = arm.ik(goal, seed=0, restarts=0, q_near=on_limit, **options)
    b = arm.ik(goal, seed=0, restarts=0, q_near=inside, **options)
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_array_equal(a.error, b.error)
    assert (np.asarray(a.status) == ck.IKStatus.OUT_OF_REACH).sum() > 50


def _floating_arm() -> ck.Arm:
    """A free-flyer base (translation limits +-1.8e308, Pinocchio's) carrying 4 revolute joints."""
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    for k in range(4):
        kind = pin.JointModelRY() if k % 2 else pin.JointModelRZ()
        up = pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.3]))
        one = np.ones(1)
        joint = model.addJoint(joint, kind, up, f"j{k}", 10 * one, 10 * one, -2 * one, 2 * one)
    tool = pin.SE3(np.eye(3), np.array([0.1, 0.0, 0.1]))
    model.addFrame(pin.Frame("tool", joint, 0, tool, pin.FrameType.OP_FRAME))
    return ck.Arm.from_model(model, "tool")


@pytest.mark.parametrize("options", [{}, {"restarts": 0}, {"seed_bank": 0, "q_near": "far"}])
def test_a_floating_base_reaches_its_own_poses(options: dict[str, Any]) -> None:
    """Defect: the starts sampled a free-flyer's translation inside its limits (+-1.8e308 m)
    or, in the seed bank, within 1e3 m of the origin: the bank's nearest start was ~100 m
    from a target 1 m away, and every start stalled. 6 of 10 reachable poses were
    OUT_OF_REACH (every one with restarts=0); the random starts were at 1e308 m."""
    arm = _floating_arm()
    rng = np.random.default_rng(0)
    q = np.zeros((10, arm.n))
    q[:, :3] = rng.uniform(-1.0, 1.0, (10, 3))
    axis = rng.normal(size=(10, 3))
    q[:, 3:7] = [pin.Quaternion(pin.exp3(a)).coeffs() for a in axis]
    q[:, 7:] = rng.uniform(-2.0, 2.0, (10, 4))
    goal = np.array(arm.fk(q))
    given = dict(options)
    if given.pop("q_near", None) == "far":  # a seed that fails: the random starts must serve
        far = np.zeros(arm.n)
        far[:3] = 50.0
        far[6] = 1.0
        given["q_near"] = far
        given["restarts"] = 40
    solution = arm.ik(goal, seed=0, **given)
    assert np.asarray(solution.ok).all(), solution.status
    model = arm.model
    data = model.createData()
    frame = model.getFrameId("tool")
    for qi, target in zip(np.asarray(solution.q), goal, strict=True):
        pin.framesForwardKinematics(model, data, qi)
        reached = data.oMf[frame]
        assert np.linalg.norm(reached.translation - target[:3, 3]) <= 1e-6
        assert np.linalg.norm(pin.log3(target[:3, :3].T @ reached.rotation)) <= 1e-6


_LIBC = ctypes.CDLL(None, use_errno=True)
_LIBC.mmap.restype = ctypes.c_void_p
_LIBC.mmap.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int, ctypes.c_int, ctypes.c_int]
_LIBC.mmap.argtypes += [ctypes.c_long]
_LIBC.mprotect.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
_LIBC.munmap.argtypes = [ctypes.c_void_p, ctypes.c_size_t]


def _guarded_rows(rows: int, width: int) -> tuple[np.ndarray, int, int]:
    """A (rows, width) float64 array that ends where an unreadable page begins, and the
    mapping's address and length (for munmap)."""
    size = rows * width * 8
    length = (-(-size // mmap.PAGESIZE) + 1) * mmap.PAGESIZE
    anonymous = mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS
    base = _LIBC.mmap(None, length, mmap.PROT_READ | mmap.PROT_WRITE, anonymous, -1, 0)
    assert base not in (None, ctypes.c_void_p(-1).value)
    guard = base + length - mmap.PAGESIZE
    assert _LIBC.mprotect(guard, mmap.PAGESIZE, 0) == 0  # PROT_NONE
    buffer = (ctypes.c_char * size).from_address(guard - size)
    return np.frombuffer(memoryview(buffer), np.float64).reshape(rows, width), base, length


@pytest.mark.skipif(sys.platform != "linux", reason="mprotect through ctypes")
@pytest.mark.parametrize("rows", [1, 2, 8, 9, 63, 64, 65, 95, 96, 97, 191, 192, 193, 4097])
def test_the_prefetch_ahead_never_reads_past_q(rows: int) -> None:
    """Held: the batch kernels ask for the q of the block after next (prefetch_ahead); a q
    that ends at an unreadable page (a guard page) runs and gives a copy's bits, at the
    blocks' edges (8 rows for a chain, 32 for D-H, 64 for the cucumber arm) and beyond."""
    cucumber = ck.CucumberArm()
    arms = [cucumber, ck.Arm(cucumber.dh), ck.Arm.from_urdf(ck.to_urdf(cucumber.dh), "tool")]
    q, base, length = _guarded_rows(rows, 4)
    try:
        q[:] = np.random.default_rng(rows).uniform(-1.0, 1.0, (rows, 4))
        copy = np.array(q)
        for arm in arms:
            for call in (arm.fk, arm.jacobian):
                np.testing.assert_array_equal(call(q), call(copy))
    finally:
        del q
        _LIBC.munmap(base, length)


def _revolute_chain(joints: int, seed: int) -> ck.Arm:
    """`joints` revolute joints about unit axes (X, Y, Z, unaligned, negative) with rotated
    placements, and a rotated tool offset: the chain solver's sizes other than 6 and 7."""
    rng = np.random.default_rng(seed)
    model = pin.Model()
    joint = 0
    for k in range(joints):
        axis = rng.normal(size=3)
        kinds = [pin.JointModelRX(), pin.JointModelRY(), pin.JointModelRZ()]
        kinds.append(pin.JointModelRevoluteUnaligned(-axis / np.linalg.norm(axis)))
        place = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(scale=0.2, size=3))
        one = np.ones(1)
        joint = model.addJoint(joint, kinds[k % 4], place, f"j{k}", one, one, -2.5 * one, 2 * one)
    tool = pin.SE3(pin.exp3(rng.normal(size=3)), np.array([0.1, -0.05, 0.2]))
    model.addFrame(pin.Frame("tool", joint, 0, tool, pin.FrameType.OP_FRAME))
    return ck.Arm.from_model(model, "tool")


@pytest.mark.parametrize("joints", [1, 2, 8, 11])
def test_chains_of_other_sizes_give_one_threads_bits_and_pinocchios_poses(
    joints: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Held: the chain solver's dynamic size (not 6 or 7) on two threads gives one thread's
    bits, and every OK row meets the tolerance by Pinocchio's own FK, inside the limits."""
    arm = _revolute_chain(joints, joints)
    rng = np.random.default_rng(joints)
    goal = np.array(arm.fk(rng.uniform(arm.lower, arm.upper, (40, arm.n))))
    goal[::7, :3, 3] *= 4.0
    target = goal if joints >= 6 else goal[:, :3, 3]
    monkeypatch.setenv("CUKEKIN_NUM_THREADS", "2")
    two = arm.ik(target, seed=1, restarts=8)
    monkeypatch.setenv("CUKEKIN_NUM_THREADS", "1")
    one = arm.ik(target, seed=1, restarts=8)
    for name in ("q", "status", "error", "iterations", "attempts"):
        np.testing.assert_array_equal(getattr(one, name), getattr(two, name), err_msg=name)
    ok = np.asarray(one.ok)
    assert ok.sum() >= 20
    model = arm.model
    data = model.createData()
    frame = model.getFrameId("tool")
    for qi, want in zip(np.asarray(one.q)[ok], goal[ok], strict=True):
        pin.framesForwardKinematics(model, data, qi)
        reached = data.oMf[frame]
        error = reached.translation - want[:3, 3]
        if target.ndim == 3:
            error = np.concatenate([error, pin.log3(want[:3, :3].T @ reached.rotation)])
        assert np.linalg.norm(error) <= 1e-6
        assert np.asarray(arm.within_limits(qi)).all()
