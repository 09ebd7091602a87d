"""The chain kernels of the compiled core (src/core/pinocchio/chain.*) against Pinocchio.

Any URDF's FK and frame Jacobian run the chain kernels when every joint that carries
the tool frame is revolute, continuous or prismatic (aligned or not); other models keep
Pinocchio's own algorithms. Both are held to Pinocchio's Python API (FK 1e-12,
Jacobian 1e-10), a single configuration to the batch bit for bit, and one thread to
many bit for bit.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from collections.abc import Iterator
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin.model._pinocchio import core_fk
from tests.reference_kinematics import model_configurations, pinocchio_fk_jacobian
from tests.robots import ROBOTS, robot_arm, robot_file

MOVING = ("revolute", "continuous", "prismatic")
ALIGNED = ("1 0 0", "0 1 0", "0 0 1", "-1 0 0", "0 -1 0", "0 0 -1")


def _numbers(draw: Any, low: float, high: float) -> str:
    return " ".join(repr(draw(st.floats(low, high))) for _ in range(3))


@st.composite
def _joint(draw: Any, name: str, parent: str, child: str) -> str:
    """One URDF joint: revolute, continuous, prismatic (aligned or unaligned axis) or fixed."""
    kind = draw(st.sampled_from((*MOVING, "fixed")))
    if draw(st.booleans()):
        axis = draw(st.sampled_from(ALIGNED))
    else:
        vector = np.array([draw(st.floats(-1.0, 1.0)) for _ in range(3)])
        norm = float(np.linalg.norm(vector))
        axis = " ".join(repr(float(v)) for v in vector / norm) if norm > 0.1 else "1 1 1"
    origin = (
        f'<origin xyz="{_numbers(draw, -0.5, 0.5)}" rpy="{_numbers(draw, -math.pi, math.pi)}"/>'
    )
    limit = ""
    if kind in ("revolute", "prismatic"):
        lower = draw(st.floats(-3.0, 0.0))
        upper = lower + draw(st.floats(0.1, 3.0))
        limit = f'<limit lower="{lower!r}" upper="{upper!r}" effort="1" velocity="2"/>'
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'{origin}<axis xyz="{axis}"/>{limit}</joint>'
    )


@st.composite
def branched_urdfs(draw: Any) -> str:
    """A tree: a chain of 1-7 joints from 'base' to 'tool' and a branch of 1-3 off it."""
    count = draw(st.integers(1, 7))
    main = ["base", *(f"link{k}" for k in range(count - 1)), "tool"]
    joints = [draw(_joint(f"j{k}", main[k], main[k + 1])) for k in range(count)]
    parent = draw(st.sampled_from(main[:-1]))
    side = [parent, *(f"side{k}" for k in range(draw(st.integers(1, 3))))]
    joints += [draw(_joint(f"s{k}", side[k], side[k + 1])) for k in range(len(side) - 1)]
    links = "".join(f'<link name="{name}"/>' for name in main + side[1:])
    # Joints in a random order: the tree, not the file, sets the order of the model's joints.
    order = draw(st.permutations(joints))
    return f'<robot name="tree">{links}{"".join(order)}</robot>'


def _any_configurations(model: Any, count: int, seed: int) -> np.ndarray:
    """Valid configurations (unit quaternions, unit cos/sin) of any model, inside finite limits."""
    rng = np.random.default_rng(seed)
    lower, upper = np.array(model.lowerPositionLimit), np.array(model.upperPositionLimit)
    with np.errstate(over="ignore"):  # a free-flyer's limits are +-DBL_MAX
        limited = np.isfinite(upper - lower) & (upper - lower < 100.0)
    rows = []
    for _ in range(count):
        q = np.array(pin.integrate(model, pin.neutral(model), rng.uniform(-3, 3, model.nv)))
        q[limited] = rng.uniform(lower[limited], upper[limited])
        rows.append(q)
    return np.array(rows).reshape(count, model.nq)


def _check_against_pinocchio(arm: ck.Arm, q: np.ndarray) -> None:
    model = arm.model
    poses, jacobians = pinocchio_fk_jacobian(model, q, arm.tool_frame_id)
    np.testing.assert_allclose(arm.fk(q), poses, rtol=0, atol=1e-12)
    np.testing.assert_allclose(arm.jacobian(q), jacobians, rtol=0, atol=1e-10)


def _check_single_is_batch(arm: ck.Arm, q: np.ndarray) -> None:
    fk, jac = arm.fk(q), arm.jacobian(q)
    for i in range(q.shape[0]):
        np.testing.assert_array_equal(arm.fk(q[i]), fk[i])
        np.testing.assert_array_equal(arm.jacobian(q[i]), jac[i])
        np.testing.assert_array_equal(arm.fk(list(q[i])), fk[i])  # a list: the same bits
    rows = q[: (q.shape[0] // 2) * 2].reshape(2, -1, arm.n)
    np.testing.assert_array_equal(
        arm.fk(rows), fk[: rows.shape[0] * rows.shape[1]].reshape(*rows.shape[:2], 4, 4)
    )


@settings(max_examples=60, deadline=None)
@given(branched_urdfs(), st.integers(0, 2**32 - 1))
def test_branched_models_match_pinocchio(urdf: str, seed: int) -> None:
    model = pin.buildModelFromXML(urdf)
    if model.nq == 0:
        return  # only fixed joints: no arm (test_any_urdf checks the error)
    arm = ck.Arm.from_urdf(urdf, tool_frame="tool")
    assert arm._core.has_chain(arm.tool_frame_id)
    q = model_configurations(model, 11, seed)
    _check_against_pinocchio(arm, q)
    _check_single_is_batch(arm, q)


@settings(max_examples=30, deadline=None)
@given(branched_urdfs(), st.integers(0, 2**32 - 1), st.floats(0.2, 3.0))
def test_continuous_joints_take_cos_sin_as_given(urdf: str, seed: int, scale: float) -> None:
    """The kernel uses (cos, sin) pairs off the unit circle as given, as Pinocchio does;
    the Arm refuses them (model/_unit_joints.py): fk would not be rigid."""
    model = pin.buildModelFromXML(urdf)
    if model.nq == 0:
        return
    arm = ck.Arm.from_urdf(urdf, tool_frame="tool")
    q = model_configurations(model, 5, seed)
    off = 0.0  # how far the pairs' norms are from 1
    for j in range(1, model.njoints):
        if model.joints[j].nq == 2:
            start = model.joints[j].idx_q
            q[:, start : start + 2] *= scale
            off = abs(scale - 1.0)
    poses, _ = pinocchio_fk_jacobian(model, q, arm.tool_frame_id)
    kernel = core_fk(arm._core, arm.tool_frame_id, q)
    np.testing.assert_allclose(kernel, poses, rtol=0, atol=1e-12)
    if off > 2e-9:  # UNIT_TOLERANCE is 1e-9
        with pytest.raises(ck.InvalidArgumentError, match="q"):
            arm.fk(q)
    elif off < 5e-10:
        _check_against_pinocchio(arm, q)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_example_robot_data_runs_the_chain(name: str) -> None:
    arm = robot_arm(name)
    assert arm._core.has_chain(arm.tool_frame_id)
    q = model_configurations(arm.model, 200, 20)
    _check_against_pinocchio(arm, q)
    _check_single_is_batch(arm, q[:20])
    huge = q[:20] + np.where(np.arange(arm.n) < 6, 1e7, 0.0)  # past the vector sincos bound
    _check_against_pinocchio(arm, huge)


def _free_flyer_ur5() -> Any:
    return pin.buildModelFromUrdf(str(robot_file(ROBOTS["ur5"][0])), pin.JointModelFreeFlyer())


def _spherical_model(on_chain: bool) -> Any:
    """RZ, then a spherical joint on the tool's chain or on a branch beside it, then RX."""
    model = pin.Model()
    placement = pin.SE3(pin.rpy.rpyToMatrix(0.3, -0.2, 0.5), np.array([0.1, 0.2, 0.3]))
    first = model.addJoint(0, pin.JointModelRZ(), placement, "first")
    ball = model.addJoint(first, pin.JointModelSpherical(), placement, "ball")
    last = model.addJoint(ball if on_chain else first, pin.JointModelRX(), placement, "last")
    model.addFrame(pin.Frame("tool", last, placement, pin.FrameType.OP_FRAME))
    return model


@pytest.mark.parametrize(
    ("make", "chained"),
    [
        (_free_flyer_ur5, False),
        (lambda: _spherical_model(on_chain=True), False),
        (lambda: _spherical_model(on_chain=False), True),
    ],
    ids=["free-flyer", "spherical-on-chain", "spherical-on-branch"],
)
def test_other_joint_types(make: Any, chained: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    """Pinocchio's path where the chain cannot go; the chain beside a branch it cannot."""
    model = make()
    frame = "tool0" if model.existFrame("tool0") else "tool"
    arm = ck.Arm.from_model(model, frame)
    assert arm._core.has_chain(arm.tool_frame_id) is chained
    q = _any_configurations(model, 40, 21)
    _check_against_pinocchio(arm, q)
    _check_single_is_batch(arm, q[:10])
    big = _any_configurations(model, 3000, 22).repeat(4, axis=0)  # threads on both paths
    fk, jac = arm.fk(big), arm.jacobian(big)
    monkeypatch.setenv("CUKEKIN_NUM_THREADS", "1")
    np.testing.assert_array_equal(arm.fk(big), fk)
    np.testing.assert_array_equal(arm.jacobian(big), jac)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_one_thread_gives_the_same_bits(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    arm = robot_arm(name)
    q = model_configurations(arm.model, 3000, 23).repeat(10, axis=0)  # many kernel grains
    fk, jac = arm.fk(q), arm.jacobian(q)
    monkeypatch.setenv("CUKEKIN_NUM_THREADS", "1")
    np.testing.assert_array_equal(arm.fk(q), fk)
    np.testing.assert_array_equal(arm.jacobian(q), jac)
    np.testing.assert_array_equal(arm.fk(q[12_345]), fk[12_345])


def test_a_frame_on_the_base_and_bad_single_input() -> None:
    urdf = (
        '<robot name="r"><link name="base"/><link name="a"/><link name="plate"/>'
        '<joint name="j" type="revolute"><parent link="base"/><child link="a"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        '<joint name="f" type="fixed"><parent link="base"/><child link="plate"/>'
        '<origin xyz="0.1 0.2 0.3" rpy="0.1 0.2 0.3"/></joint></robot>'
    )
    arm = ck.Arm.from_urdf(urdf, tool_frame="plate")
    assert arm._core.has_chain(arm.tool_frame_id)
    q = np.array([[0.5], [-0.2]])
    _check_against_pinocchio(arm, q)
    np.testing.assert_array_equal(arm.jacobian(q), np.zeros((2, 6, 1)))
    core, frame = arm._core, arm.tool_frame_id
    for bad in ([np.nan], np.zeros(2), [1], np.zeros(1, np.float32), np.zeros((1, 1)), "x", None):
        assert core.fk1(frame, bad) is None and core.jacobian1(frame, bad) is None
    np.testing.assert_array_equal(arm.fk([1]), arm.fk(np.ones(1)))  # ints: the general path
    with pytest.raises(ck.NonFiniteError, match=r"^q:"):
        arm.fk([np.nan])
    with pytest.raises(ck.ShapeError, match=r"^q:"):
        arm.jacobian(np.zeros(2))
    with pytest.raises(ValueError, match="frame"):
        core.fk1(10_000, np.zeros(1))


MIMIC_URDF = (
    '<robot name="mimic"><link name="base"/><link name="l1"/><link name="l2"/><link name="tool"/>'
    '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
    '<origin xyz="0.1 0 0.2"/><axis xyz="0 0 1"/>'
    '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
    '<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>'
    '<origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>'
    '<limit lower="-3" upper="3" effort="1" velocity="1"/>'
    '<mimic joint="j1" multiplier="2" offset="0.1"/></joint>'
    '<joint name="j3" type="revolute"><parent link="l2"/><child link="tool"/>'
    '<origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>'
    '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>'
)


def test_a_model_with_mimic_joints_is_refused_not_crashed_on() -> None:
    # Pinocchio 4.1 cannot load its own serialized text of a mimic joint back (FK of the
    # copy segfaults, in Python too): from_model refuses such a model with our error.
    model = pin.buildModelFromXML(MIMIC_URDF, mimic=True)
    assert any(joint.shortname() == "JointModelMimic" for joint in model.joints)
    with pytest.raises(ck.InvalidArgumentError, match="mimic") as info:
        ck.Arm.from_model(model, "tool")
    assert info.value.argument == "model"
    # Without mimic=True the parser keeps j2 a joint of its own: the chain kernels run it.
    arm = ck.Arm.from_model(pin.buildModelFromXML(MIMIC_URDF), "tool")
    q = np.array([0.3, -0.4, 0.5])
    data = arm.model.createData()
    pin.forwardKinematics(arm.model, data, q)
    frame = arm.tool_frame_id
    pin.updateFramePlacement(arm.model, data, frame)
    np.testing.assert_allclose(arm.fk(q), data.oMf[frame].homogeneous, rtol=0, atol=1e-12)


def _near_start(arm: ck.Arm, q: np.ndarray, seed: int) -> np.ndarray:
    """Starts 0.02 (rad or m) from q, inside the limits: one nearby solution to converge to."""
    rng = np.random.default_rng(seed)
    start: np.ndarray = np.clip(q + rng.uniform(-0.02, 0.02, q.shape), arm.lower, arm.upper)
    return start


@settings(max_examples=40, deadline=None)
@given(branched_urdfs(), st.integers(0, 2**32 - 1), st.sampled_from(["pose", "position"]))
def test_ik_on_the_chain_matches_the_pinocchio_path(urdf: str, seed: int, target: str) -> None:
    """The IK of a chain of 1-dof joints (its own frame and Jacobian, fixed-size LM) against
    the path on Pinocchio's frame Jacobian, which an equality row (0 q = 0) selects.

    From a start near an in-limit configuration both converge to the same solution, each
    reaching the target by Pinocchio's FK; a wrong Jacobian column (a prismatic or unaligned
    joint, a side branch's column) would not converge, or not in as few iterations.
    """
    model = pin.buildModelFromXML(urdf)
    if model.nq == 0 or model.nq != model.nv:
        return  # no arm, or a continuous joint (the chain IK takes 1-dof joints only)
    arm = ck.Arm.from_urdf(urdf, tool_frame="tool")
    q = model_configurations(model, 6, seed)
    poses = arm.fk(q)
    goal = poses if target == "pose" else poses[:, :3, 3].copy()
    start = _near_start(arm, q, seed)
    chain = arm.ik(goal, q_near=start, restarts=0, max_iterations=60)
    zero_row = (np.zeros((1, arm.nv)), np.zeros(1))
    generic = arm.ik(goal, q_near=start, restarts=0, max_iterations=60, equality=zero_row)
    np.testing.assert_array_equal(np.asarray(chain.status), np.asarray(generic.status))
    ok = np.asarray(chain.ok)
    np.testing.assert_allclose(np.asarray(chain.q)[ok], np.asarray(generic.q)[ok], atol=1e-8)
    reached = pinocchio_fk_jacobian(model, np.asarray(chain.q)[ok], arm.tool_frame_id)[0]
    np.testing.assert_allclose(reached[:, :3, 3], poses[ok, :3, 3], atol=1e-9)
    if target == "pose":
        np.testing.assert_allclose(reached[:, :3, :3], poses[ok, :3, :3], atol=1e-9)
    assert np.all(np.abs(np.asarray(chain.iterations) - np.asarray(generic.iterations)) <= 2)


def test_ik_on_the_chain_with_a_joint_held_at_its_limit() -> None:
    """A target whose solution has a joint on its limit: the active set holds it there (the
    shoulder's limits narrowed to +-3 rad, less than a turn: no turn back inside them)."""
    model = pin.Model(robot_arm("ur5").model)
    model.lowerPositionLimit[1], model.upperPositionLimit[1] = -3.0, 3.0
    arm = ck.Arm.from_model(model, robot_arm("ur5").tool_frame)
    q = np.array([0.3, -1.0, 1.2, -0.4, 0.8, 0.1])
    q[1] = arm.lower[1]  # the shoulder on its lower limit
    goal = arm.fk(q)
    start = np.clip(q + 0.05, arm.lower, arm.upper)
    solution = arm.ik(goal, q_near=start, restarts=0)
    assert solution.all_ok
    np.testing.assert_allclose(np.asarray(solution.q), q, atol=1e-8)
    assert arm.within_limits(np.asarray(solution.q))


@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_ik_steps_a_turn_back_inside_limits_that_span_more(side: float) -> None:
    """A joint whose limits span more than a turn (the UR5's shoulder, +-2 pi) that a step
    takes past a limit lands a turn back inside them, on the chain and Pinocchio's path
    alike: the same pose, inside the limits. Clamped there instead, the start rested on the
    limit (JOINT_LIMIT) though a solution lies inside them."""
    arm = robot_arm("ur5")
    limit = arm.upper[1] if side > 0 else arm.lower[1]
    beyond = np.array([0.3, limit + side * 0.03, 1.2, -0.4, 0.8, 0.1])  # the goal's angle: past it
    goal = arm.fk(beyond)
    start = beyond.copy()
    start[1] = limit - side * 0.02  # inside, the goal 0.05 rad on, past the limit
    wrapped = beyond.copy()
    wrapped[1] -= side * 2 * np.pi
    zero_row = (np.zeros((1, arm.nv)), np.zeros(1))  # selects Pinocchio's path, reads no q
    for equality in (None, zero_row):
        solution = arm.ik(goal, q_near=start, restarts=0, equality=equality)
        assert solution.all_ok
        got = np.asarray(solution.q)
        assert arm.within_limits(got)
        np.testing.assert_allclose(got, wrapped, atol=1e-8)
    # An equality row that reads the joint keeps it from turning (A q = b is not periodic).
    reads = np.zeros((1, arm.nv))
    reads[0, 1] = 1e-9
    held = arm.ik(goal, q_near=start, restarts=0, equality=(reads, np.array([1e-9 * start[1]])))
    assert not held.all_ok


def _ok_rows_on_both_paths(
    arm: ck.Arm, goal: np.ndarray, start: np.ndarray
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """``(ok, q of the ok rows)`` of ``arm.ik(goal, q_near=start)`` on the chain path, then on
    Pinocchio's (an equality row of zeros selects it, reading no q), each checked first: over
    90 % solved, every ok row inside the limits and on its goal (Pinocchio's FK)."""
    zero_row = (np.zeros((1, arm.nv)), np.zeros(1))
    for equality in (None, zero_row):
        solution = arm.ik(goal, q_near=start, equality=equality)
        ok = np.asarray(solution.ok)
        got = np.asarray(solution.q)[ok]
        assert ok.mean() > 0.9
        assert arm.within_limits(got).all()
        reached = pinocchio_fk_jacobian(arm.model, got, arm.tool_frame_id)[0]
        np.testing.assert_allclose(reached, goal[ok], atol=1e-9)
        yield ok, got


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 0.3))
def test_turns_keep_every_solution_inside_the_limits(seed: int, margin: float) -> None:
    """Goals whose joints lie near the UR5's +-2 pi limits (within ``margin`` [rad]), from
    starts near them on either side: every OK row is inside the limits and reaches its goal
    (Pinocchio's FK), on the chain path and Pinocchio's alike, and one thread gives the
    bits of two."""
    arm = robot_arm("ur5")
    rng = np.random.default_rng(seed)
    q = rng.uniform(arm.lower, arm.upper, (40, arm.n))
    near = rng.random(q.shape) < 0.5
    edge = np.where(rng.random(q.shape) < 0.5, arm.lower + margin, arm.upper - margin)
    q = np.where(near, edge, q)
    goal = arm.fk(q)
    start = np.clip(q + rng.uniform(-0.3, 0.3, q.shape), arm.lower, arm.upper)
    for _ in _ok_rows_on_both_paths(arm, goal, start):
        pass  # each path's ok rows are inside the limits and reach their goals
    threads = arm.ik(goal, q_near=start)  # 40 rows: two threads' chunks
    before = os.environ.get("CUKEKIN_NUM_THREADS")
    os.environ["CUKEKIN_NUM_THREADS"] = "1"
    try:
        one = arm.ik(goal, q_near=start)
    finally:
        if before is None:
            del os.environ["CUKEKIN_NUM_THREADS"]
        else:
            os.environ["CUKEKIN_NUM_THREADS"] = before
    np.testing.assert_array_equal(np.asarray(threads.q), np.asarray(one.q))
    np.testing.assert_array_equal(np.asarray(threads.iterations), np.asarray(one.iterations))


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_periodic_joints_come_back_the_turn_nearest_q_near(seed: int) -> None:
    """A UR5 solution's joints whose limits span a turn or more are the
    turn of the solution nearest ``q_near`` that lies inside the limits: a restart from the
    seed bank, or the turn back of a step, ends anywhere in +-2 pi, and a caller that gives
    its present configuration wants the motion to the solution, not a turn more. The pose
    is the solver's (Pinocchio's FK), and one turn either way is farther or outside."""
    arm = robot_arm("ur5")
    rng = np.random.default_rng(seed)
    goal = arm.fk(rng.uniform(arm.lower, arm.upper, (60, arm.n)))
    near = rng.uniform(arm.lower, arm.upper, (60, arm.n))  # unrelated starts: restarts run
    for ok, got in _ok_rows_on_both_paths(arm, goal, near):
        periodic = (arm.upper - arm.lower) >= 2 * np.pi
        assert periodic.sum() >= 5  # the elbow's +-pi spans a turn by 4e-13 rad
        distance = np.abs(got - near[ok])
        for turn in (-2 * np.pi, 2 * np.pi):
            other = got + turn
            inside = (other >= arm.lower) & (other <= arm.upper)
            nearer = inside & (np.abs(other - near[ok]) < distance) & periodic
            assert not nearer.any(), np.argwhere(nearer)


def test_a_q_near_beyond_2_53_turns_returns() -> None:
    """``q_near`` may lie outside the limits (it is only a start): one of 1e17 or 1e300 rad
    asked nearest_turn for 1.6e16 or 1.6e299 turns, where a float ``k += 1`` leaves ``k``
    as it was, and the solve never ended (Ctrl-C could not stop it). In a child with a
    deadline: every row is solved, inside the limits, on its goal, on both paths; and the
    same for limits of +-1e308 rad (the next test's, which asked for 1.6e307 turns)."""
    code = """if True:
        import numpy as np
        from tests.robots import robot_arm
        from tests.reference_kinematics import pinocchio_fk_jacobian
        arm = robot_arm("ur5")
        goal = arm.fk(np.full(arm.n, 0.3))
        zero_row = (np.zeros((1, arm.nv)), np.zeros(1))
        for near in (1e17, -1e17, 1e300, -1e300, 1.7e308):
            for equality in (None, zero_row):
                solution = arm.ik(goal, q_near=np.full(arm.n, near), equality=equality)
                q = np.asarray(solution.q)
                assert solution.all_ok and arm.within_limits(q), (near, q)
                reached = pinocchio_fk_jacobian(arm.model, q[None], arm.tool_frame_id)[0][0]
                np.testing.assert_allclose(reached, goal, atol=1e-9)
        from tests.test_chain import test_a_turn_of_huge_limits_keeps_the_pose_and_tells_its_error
        test_a_turn_of_huge_limits_keeps_the_pose_and_tells_its_error(1e308)
        print("solved")
    """
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0 and done.stdout.strip() == "solved", done.stderr[-2000:]


@pytest.mark.parametrize("limit", [1e6, 1e15])
def test_a_turn_of_huge_limits_keeps_the_pose_and_tells_its_error(limit: float) -> None:
    """Limits of +-``limit`` rad and ``q_near`` on them: the turn nearest it is ~``limit``,
    where a double's angle is a ulp off (0.125 rad at 1e15), and the row came back OK
    (residual 0) 4 cm off its goal (1e15), 7e-11 m (1e6, over the 1e-12 m tolerance).
    Every OK row now reaches its goal within the tolerance (Pinocchio's FK) and its
    residual is the returned q's error, on both paths."""
    arm = ck.Arm.from_urdf(_planar_urdf(0.5, 0.4, -limit, limit), tool_frame="tool")
    goal = arm.fk(np.array([0.3, 0.7]))[:3, 3]
    zero_row = (np.zeros((1, arm.nv)), np.zeros(1))  # selects Pinocchio's path, reads no q
    for near in (limit, -limit, 0.5 * limit):
        for equality in (None, zero_row):
            solution = arm.ik(goal, q_near=np.array([near, -near]), equality=equality)
            assert solution.all_ok
            q = np.asarray(solution.q)
            assert arm.within_limits(q)
            reached = pinocchio_fk_jacobian(arm.model, q[None], arm.tool_frame_id)[0][0]
            miss = float(np.linalg.norm(reached[:3, 3] - goal))
            assert miss <= 1e-12, (near, q, miss)
            assert abs(float(solution.residual) - miss) <= 1e-15


def _planar_urdf(first: float, second: float, lower: float, upper: float) -> str:
    """Two revolute joints about z, ``first`` [m] apart, the tool ``second`` [m] past the
    second; both with limits [``lower``, ``upper``] [rad]."""
    limit = f'<axis xyz="0 0 1"/><limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/>'
    return (
        '<robot name="planar"><link name="l0"/><link name="l1"/><link name="l2"/>'
        '<link name="tool"/><joint name="j0" type="revolute"><parent link="l0"/>'
        f'<child link="l1"/>{limit}</joint><joint name="j1" type="revolute">'
        f'<parent link="l1"/><child link="l2"/><origin xyz="{first} 0 0"/>{limit}</joint>'
        '<joint name="jt" type="fixed"><parent link="l2"/><child link="tool"/>'
        f'<origin xyz="{second} 0 0"/></joint></robot>'
    )


@pytest.mark.parametrize(
    ("goal_q", "start", "tolerance"),
    [([-1.1, -1.2], [1.8, 0.2], 1e-5), ([-0.9, 2.0], [2.0, 2.6], 1e-4)],
)
def test_a_step_of_more_than_a_turn_past_a_limit_stays_inside(
    goal_q: list[float], start: list[float], tolerance: float
) -> None:
    """A 2 mm last link gives its joint LM steps of several turns (its column is short): one
    past a limit of +-4 rad went one turn back, still outside them, and the chain path
    (which clamps nothing after) returned it OK, 5.08 rad against an upper limit of 4. Every
    OK row is inside the limits, on both paths, and reaches its goal (Pinocchio's FK)."""
    arm = ck.Arm.from_urdf(_planar_urdf(0.06, 0.002, -4.0, 4.0), tool_frame="tool")
    goal = arm.fk(np.array(goal_q))[:3, 3]
    zero_row = (np.zeros((1, arm.nv)), np.zeros(1))  # selects Pinocchio's path, reads no q
    for equality in (None, zero_row):
        solution = arm.ik(
            goal, q_near=np.array(start), restarts=0, tolerance=tolerance, equality=equality
        )
        assert solution.all_ok
        got = np.asarray(solution.q)
        assert arm.within_limits(got), got
        reached = pinocchio_fk_jacobian(arm.model, got[None], arm.tool_frame_id)[0][0]
        assert np.linalg.norm(reached[:3, 3] - goal) <= tolerance


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_long_steps_on_short_links_stay_inside_the_limits(seed: int) -> None:
    """Random goals and starts (a third on a limit) on the 2 mm link's arm, its limits
    spanning a turn and more: every OK row of a loose tolerance (where a long step's
    landing is accepted) is inside the limits, on the chain path and Pinocchio's."""
    rng = np.random.default_rng(seed)
    lower = float(rng.uniform(-4.0, -1.0))
    upper = lower + 2 * np.pi + float(rng.choice([0.0, 0.5, 3.0]))
    arm = ck.Arm.from_urdf(_planar_urdf(0.06, 0.002, lower, upper), tool_frame="tool")
    goal = arm.fk(rng.uniform(arm.lower, arm.upper, (500, 2)))[:, :3, 3]
    start = rng.uniform(arm.lower, arm.upper, (500, 2))
    edge = rng.random(start.shape) < 1 / 3
    start[edge] = np.where(rng.random(start.shape) < 0.5, arm.lower, arm.upper)[edge]
    zero_row = (np.zeros((1, arm.nv)), np.zeros(1))
    for equality in (None, zero_row):
        solution = arm.ik(goal, q_near=start, restarts=1, tolerance=1e-3, equality=equality)
        ok = np.asarray(solution.ok)
        assert ok.mean() > 0.9
        assert arm.within_limits(np.asarray(solution.q)[ok]).all()


def test_a_periodic_joint_on_its_limit_is_no_joint_limit() -> None:
    """A start with the UR5's last wrist on its +2 pi limit (it turns the tool, which a
    position target does not read: it never moves off it) and a budget too short to reach
    the goal: OUT_OF_REACH, not JOINT_LIMIT, on both paths. A joint whose limits span a
    turn reaches every pose of its a turn away: its limit holds nothing. The same start on
    the wrist's limit narrowed to 3 rad (less than a turn) is still JOINT_LIMIT."""
    ur5 = robot_arm("ur5")
    narrowed = pin.Model(ur5.model)
    narrowed.lowerPositionLimit[5], narrowed.upperPositionLimit[5] = -3.0, 3.0
    zero_row = (np.zeros((1, ur5.nv)), np.zeros(1))  # selects Pinocchio's path, reads no q
    cases = (
        (ur5, ck.IKStatus.OUT_OF_REACH),
        (ck.Arm.from_model(narrowed, ur5.tool_frame), ck.IKStatus.JOINT_LIMIT),
    )
    for arm, status in cases:
        goal = arm.fk(np.array([0.3, -1.0, 1.2, -0.4, 0.8, 0.1]))[:3, 3]
        start = np.array([2.0, -2.5, 0.3, 1.0, -1.0, arm.upper[5]])
        for equality in (None, zero_row):
            solution = arm.ik(goal, q_near=start, restarts=0, max_iterations=1, equality=equality)
            assert solution.status == status, (arm.upper[5], equality is None)


def _long_chain_urdf(count: int) -> str:
    """A chain of ``count`` joints: revolute about x, y and z in turn, every fifth prismatic."""
    links = "".join(f'<link name="l{k}"/>' for k in range(count + 1))
    joints = "".join(
        f'<joint name="j{k}" type="{"prismatic" if k % 5 == 4 else "revolute"}">'
        f'<parent link="l{k}"/><child link="l{k + 1}"/>'
        f'<origin xyz="0 0.1 0.05" rpy="0.3 0.2 0.1"/>'
        f'<axis xyz="{("0 0 1", "0 1 0", "1 0 0")[k % 3]}"/>'
        f'<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>'
        for k in range(count)
    )
    return f'<robot name="long">{links}{joints}</robot>'


@pytest.mark.parametrize("count", [8, 16, 17])
def test_ik_of_long_chains_and_hostile_targets(count: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """8 and 16 joints take the chain IK of any size, 17 Pinocchio's path: all solve their
    FK images, the same bits on one thread as on all; a target 1e300 m away is out of reach
    (within its budget), an infinite one NON_FINITE."""
    arm = ck.Arm.from_urdf(_long_chain_urdf(count), tool_frame=f"l{count}")
    q = np.random.default_rng(count).uniform(arm.lower, arm.upper, (12, arm.n))
    goal = arm.fk(q)
    goal[0, 0, 3] = 1e300
    goal[1, :3, 3] = np.inf
    solution = arm.ik(goal)
    status = np.asarray(solution.status)
    assert status[0] == ck.IKStatus.OUT_OF_REACH and status[1] == ck.IKStatus.NON_FINITE
    assert np.all(status[2:] == ck.IKStatus.OK)
    assert int(np.max(solution.iterations)) <= 30 * 51
    reached = arm.fk(np.asarray(solution.q)[2:])
    np.testing.assert_allclose(reached, goal[2:], atol=1e-9)
    monkeypatch.setenv("CUKEKIN_NUM_THREADS", "1")
    np.testing.assert_array_equal(np.asarray(arm.ik(goal).q), np.asarray(solution.q))
