"""The sweep containment behind the planner's motion checks (issue 33 item 1).

The planner (src/core/plan/motion.hpp) proves a piece ``[t0, t0 + w]`` of a straight
joint motion ``a -> b`` free by testing its middle configuration at the margin plus
``B_j w / 2``, ``B_j = W_j . |b - a|`` (``W``: :meth:`CollisionChecker.motion_weights`
for an arm shape against the scene, ``_pair_weights`` for a self pair). That is sound
when, at every configuration of the piece,

- every point of every arm shape lies within ``W_g . |q - q_mid|`` of where it is at
  the middle (so within ``W_g . |b - a| w / 2``), and so inside the shape's balls
  (the sphere model that prunes the checks, through the binding) at the middle,
  inflated by that bound;
- the distance between any two points of a self pair's shapes differs from the
  middle's by at most ``W_p . |q - q_mid|`` (a joint that carries both shapes
  rigidly is left out of ``W_p``).

Checked on every mesh vertex, and on random interior and surface points (with the
extreme points) of the primitive shapes, of the Panda (its meshes, its mimic finger),
the UR5 with the cucumber gripper, the cucumber arm with its gripper and with an
end-effector of every primitive kind, locked arms, a mimic joint of multiplier -2 and
an arm with prismatic joints mid-chain (one a mimic), over random motions, piece widths
from 1e-3 to 1, and 17 configurations per piece. The bounds are tight too: 0.9 W breaks
the containment on every one of these arms.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from tests.collision_oracle import in_balls
from tests.panda_scene import panda_checker
from tests.robots import mimic_urdf, prismatic_urdf, robot_arm, robot_file

DENSE = 17  # configurations per piece, its ends and middle among them
PAIR_POINTS = 48  # points per shape in the self pairs' distance checks
ATOL = 1e-9  # [m] float rounding of the transforms (the arms are about 1 m)


def _share() -> str:
    return str(robot_file("ur_description/urdf/ur5_robot.urdf").parents[4])


def _probe() -> ck.EndEffector:
    """One shape of every primitive kind, turned and off the tool's origin."""
    turn = np.eye(4)
    turn[:3, :3] = pin.rpy.rpyToMatrix(0.4, -0.7, 1.1)
    shapes = []
    kinds = {"sphere": (0.03,), "box": (0.08, 0.03, 0.05), "capsule": (0.02, 0.1)}
    kinds["cylinder"] = (0.025, 0.07)
    for k, (kind, params) in enumerate(kinds.items()):
        placement = turn.copy()
        placement[:3, 3] = (0.05 * k, -0.03, 0.04 + 0.02 * k)
        shapes.append(ck.EndEffectorShape(f"probe{k}", kind, params, placement))  # type: ignore[arg-type]
    return ck.EndEffector(tuple(shapes))


CHECKERS = (
    "panda",
    "panda-locked",
    "ur5",
    "cucumber",
    "cucumber-probe",
    "cucumber-locked",
    "mimic",
    "prismatic",
)


@cache
def _checker(name: str) -> ck.CollisionChecker:
    srdf = "panda_description/srdf/panda.srdf"
    if name == "panda":
        return panda_checker()
    if name == "panda-locked":  # the finger held holds its mimic too
        arm = robot_arm("panda").locked({"panda_joint3": 0.4, "panda_finger_joint1": 0.02})
        return ck.CollisionChecker(arm, ck.Scene(), package_dirs=[_share()], srdf=robot_file(srdf))
    if name == "ur5":
        ur5 = robot_arm("ur5")
        return ck.CollisionChecker(
            ur5,
            ck.Scene(),
            package_dirs=[_share()],
            srdf=robot_file("ur_description/srdf/ur5.srdf"),
            end_effector=ck.default_end_effector(ur5),
        )
    if name == "cucumber":
        return ck.CollisionChecker(ck.CucumberArm(), ck.Scene())
    if name == "cucumber-probe":
        return ck.CollisionChecker(ck.CucumberArm(), ck.Scene(), end_effector=_probe())
    if name == "cucumber-locked":
        arm = ck.CucumberArm().locked({"shoulder": 0.5})
        return ck.CollisionChecker(arm, ck.Scene(), end_effector=ck.default_end_effector(arm))
    if name == "prismatic":
        return ck.CollisionChecker(ck.Arm.from_urdf(prismatic_urdf()), ck.Scene())
    assert name == "mimic"
    return ck.CollisionChecker(ck.Arm.from_urdf(mimic_urdf()), ck.Scene())


def _primitive_points(kind: str, p: tuple[float, ...], rng: np.random.Generator) -> np.ndarray:
    """Random points on the surface and inside a primitive, its extreme points among them."""
    n = 600
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    inside = rng.uniform(size=(n, 1))
    if kind == "sphere":
        return np.concatenate([direction * p[0], direction * p[0] * inside])
    if kind == "box":
        half = 0.5 * np.array(p[:3])
        surface = rng.uniform(-half, half, (n, 3))
        axis = rng.integers(0, 3, n)
        surface[np.arange(n), axis] = np.sign(rng.normal(size=n)) * half[axis]
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        return np.concatenate([surface, surface * inside, corners * half])
    radius, half_length = p[0], 0.5 * p[1]
    z = rng.uniform(-half_length, half_length, n)
    angle = rng.uniform(0, 2 * np.pi, n)
    rim = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), z])
    if kind == "cylinder":
        edges = rim * (1, 1, 0) + np.sign(rng.normal(size=(n, 1))) * (0, 0, half_length)
        caps = edges * np.column_stack([np.sqrt(inside), np.sqrt(inside), np.ones(n)])
        return np.concatenate([rim, edges, caps, rim * inside])
    ends = np.sign(rng.normal(size=(n, 1))) * np.array([0.0, 0.0, half_length])
    return np.concatenate([rim, ends + direction * radius, ends + direction * radius * inside])


@dataclass(frozen=True)
class _Arm:
    """A checker's shapes as points (each shape's frame) and its balls and bounds."""

    checker: ck.CollisionChecker
    points: tuple[np.ndarray, ...]  # (N_g, 3) per shape
    coarse: tuple[np.ndarray, ...]  # (C_g, 4) per shape: centre (shape frame), radius
    fine: tuple[np.ndarray, ...]  # (F_g, 4)
    groups: tuple[np.ndarray, ...]  # (C_g + 1,): coarse ball i holds fine[groups[i]:groups[i+1]]
    weights: np.ndarray  # (S, n)
    pairs: np.ndarray  # (P, 2) self pairs
    pair_weights: np.ndarray  # (P, n)
    data: Any

    def placements(self, q: np.ndarray) -> np.ndarray:
        """The shapes' shape-to-world transforms at each configuration, (K, S, 4, 4)."""
        model = self.checker.arm.model
        out = np.empty((len(q), len(self.points), 4, 4))
        for k, row in enumerate(q):
            pin.forwardKinematics(model, self.data, row)
            for g, shape in enumerate(self.checker.shapes):
                joint = self.data.oMi[shape.joint].homogeneous
                out[k, g] = joint @ np.asarray(shape.transform_shape_to_joint)
        return out


@cache
def _arm(name: str) -> _Arm:
    checker = _checker(name)
    rng = np.random.default_rng(7)
    points = []
    for shape in checker.shapes:
        if shape.kind == "mesh":
            assert shape.vertices is not None
            points.append(np.asarray(shape.vertices, dtype=float))
        else:
            points.append(_primitive_points(shape.kind, tuple(shape.params), rng))
    core = checker._core
    count = len(checker.shapes)
    pairs = np.array(
        [[[s.name for s in checker.shapes].index(n) for n in pair] for pair in checker.self_pairs],
        dtype=np.int64,
    ).reshape(-1, 2)
    return _Arm(
        checker,
        tuple(points),
        tuple(np.array(core.balls(g, False)).reshape(-1, 4) for g in range(count)),
        tuple(np.array(core.balls(g, True)).reshape(-1, 4) for g in range(count)),
        tuple(np.array(core.ball_groups(g)) for g in range(count)),
        np.asarray(checker.motion_weights()),
        pairs,
        np.asarray(checker._pair_weights()),
        checker.arm.model.createData(),
    )


def _piece(arm: ck.Arm, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A random motion a -> b, and the configurations of one piece and its middle.

    Returns ``(q, mid, delta)``: ``q`` (DENSE, n) from ``t0`` to ``t0 + w``, ``mid`` its
    middle, ``delta = |b - a|``. The width is log-uniform in [1e-3, 1] and ``t0`` inside
    the motion, as the planner's pieces are.
    """
    rng = np.random.default_rng(seed)
    low = np.maximum(arm.lower, -np.pi)
    high = np.minimum(arm.upper, np.pi)
    a, b = rng.uniform(low, high, (2, arm.n))
    if rng.uniform() < 0.3:  # some motions move one joint only
        keep = rng.integers(arm.n)
        b = np.where(np.arange(arm.n) == keep, b, a)
    width = 10.0 ** rng.uniform(-3.0, 0.0)
    t0 = rng.uniform(0.0, 1.0 - width)
    t = np.linspace(t0, t0 + width, DENSE)
    q = a + t[:, None] * (b - a)
    return q, q[DENSE // 2], np.abs(b - a) * width


def _world(m: np.ndarray, points: np.ndarray) -> np.ndarray:
    """``points`` (N, 3) by the transforms ``m`` (..., 4, 4): (..., N, 3)."""
    out: np.ndarray = points @ np.swapaxes(m[..., :3, :3], -1, -2) + m[..., None, :3, 3]
    return out


def _world_balls(m: np.ndarray, balls: np.ndarray) -> np.ndarray:
    """Balls (B, 4) in a shape's frame, moved by its transform ``m`` (4, 4)."""
    return np.column_stack([_world(m, balls[:, :3]), balls[:, 3]])


def _sweep_violations(arm: _Arm, seed: int, scale: float = 1.0) -> list[str]:
    """What one random piece breaks of the containment, with bounds ``scale`` times W."""
    q, mid, delta = _piece(arm.checker.arm, seed)
    frames = arm.placements(np.vstack([q, mid[None]]))
    at, middle = frames[:-1], frames[-1]
    steps = np.abs(q - mid)  # (K, n)
    found = []
    for g, shape in enumerate(arm.checker.shapes):
        moved = _world(at[:, g], arm.points[g])  # (K, N, 3)
        there = _world(middle[g], arm.points[g])  # (N, 3)
        travel = np.linalg.norm(moved - there, axis=2)  # (K, N)
        bound = scale * (steps @ arm.weights[g])  # (K,)
        over = travel - bound[:, None]
        if over.max() > ATOL:
            found.append(f"{shape.name}: a point moves {over.max():.3g} m beyond W . |dq|")
        grow = scale * float(arm.weights[g] @ delta) / 2.0 + ATOL
        balls = tuple(
            _world_balls(middle[g], b) if b.ndim == 2 else b
            for b in (arm.coarse[g], arm.fine[g], arm.groups[g])
        )
        outside = ~in_balls(moved.reshape(-1, 3), balls, grow)  # type: ignore[arg-type]
        if outside.any():
            found.append(f"{shape.name}: {outside.sum()} points outside the grown balls")
    rng = np.random.default_rng(seed)
    chosen = [
        p if len(p) <= PAIR_POINTS else p[rng.choice(len(p), PAIR_POINTS, replace=False)]
        for p in arm.points
    ]
    for p, (i, j) in enumerate(arm.pairs):
        a_at, a_mid = _world(at[:, i], chosen[i]), _world(middle[i], chosen[i])
        b_at, b_mid = _world(at[:, j], chosen[j]), _world(middle[j], chosen[j])
        d_at = np.linalg.norm(a_at[:, :, None] - b_at[:, None, :], axis=3)  # (K, Na, Nb)
        d_mid = np.linalg.norm(a_mid[:, None] - b_mid[None, :], axis=2)
        change = np.abs(d_at - d_mid).reshape(len(q), -1).max(axis=1)
        over = change - scale * (steps @ arm.pair_weights[p])
        if over.max() > ATOL:
            names = arm.checker.self_pairs[p]
            found.append(f"pair {names}: distance changes {over.max():.3g} m beyond W_p . |dq|")
    return found


@pytest.mark.parametrize("name", CHECKERS)
@settings(max_examples=12, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**32 - 1))
def test_every_point_stays_in_its_balls_grown_by_the_bound(name: str, seed: int) -> None:
    arm = _arm(name)
    assert not _sweep_violations(arm, seed)


@pytest.mark.parametrize("name", CHECKERS)
def test_the_setups_exercise_what_they_name(name: str) -> None:
    arm = _arm(name)
    shapes = arm.checker.shapes
    kinds = {s.kind for s in shapes}
    ends = [s for s in shapes if s.name.startswith("end_effector/")]
    if name.startswith("panda"):
        assert "mesh" in kinds
        assert len(arm.pairs) > 5
    if name == "panda":
        assert any("Mimic" in j.shortname() for j in arm.checker.arm.model.joints)
    if name == "ur5":
        assert "mesh" in kinds and len(ends) == 4
    if name == "cucumber-probe":
        assert {s.kind for s in ends} == {"sphere", "box", "capsule", "cylinder"}
    if name.endswith("locked"):
        assert isinstance(arm.checker.arm, ck.LockedArm)
    if name in ("mimic", "prismatic"):
        reads = arm.checker.arm.core.joint_reads()
        rule = (-2.0, 0.1) if name == "mimic" else (1.5, -0.05)
        assert any(r[3:] == rule for r in reads)
        assert len(arm.pairs) >= 1
    if name == "prismatic":
        assert arm.checker.arm.n == 3
        assert sum("Prismatic" in r[0] for r in reads) == 2
    assert all(len(p) for p in arm.points)


@pytest.mark.parametrize("name", CHECKERS)
def test_a_bound_too_small_is_caught(name: str) -> None:
    # The check can fail, and the bounds are tight: with W shrunk by 10 %, some of 40
    # pieces breaks the containment on every arm (this test asserts it).
    arm = _arm(name)
    assert any(_sweep_violations(arm, seed, scale=0.9) for seed in range(40))


@pytest.mark.parametrize("name", ["panda", "cucumber"])
def test_the_planner_takes_these_bounds(name: str) -> None:
    # What the tests above prove is what plan_path hands the C++ motion checks.
    from cukekin.collision._planner import _weights

    arm = _arm(name)
    np.testing.assert_array_equal(_weights(arm.checker), np.vstack([arm.weights, arm.pair_weights]))


def test_the_pair_bound_leaves_out_joints_that_carry_both_shapes() -> None:
    # A self pair's W_p is smaller than the sum of its shapes' W where a joint carries
    # both (the first joint, for every pair of two moving shapes), and the containment
    # above holds with it.
    arm = _arm("panda")
    i, j = arm.pairs.T
    assert (arm.pair_weights <= arm.weights[i] + arm.weights[j]).all()
    joints = np.array([s.joint for s in arm.checker.shapes])
    moving = (joints[i] > 0) & (joints[j] > 0)
    assert moving.sum() > 5 and (~moving).sum() > 0
    assert (arm.pair_weights[moving, 0] == 0.0).all()
    assert (arm.pair_weights[~moving, 0] > 0.0).all()  # the base's shapes against the rest


@cache
def _scene_checker(name: str) -> ck.CollisionChecker:
    if name == "panda":  # its base is 1 cm above the table: a margin of 1 cm is never kept
        return panda_checker()
    row = ck.plant_row(plants=5, fruit_per_plant=3, seed=2).scene
    if name == "ur5":
        ur5 = robot_arm("ur5")
        return ck.CollisionChecker(
            ur5, row, package_dirs=[_share()], end_effector=ck.default_end_effector(ur5)
        )
    return ck.CollisionChecker(ck.CucumberArm(), row, margin=0.01)


@pytest.mark.parametrize("name", ["panda", "ur5", "cucumber"])
def test_a_piece_proven_at_its_middle_is_free_throughout(name: str) -> None:
    # End to end, as motion.cpp tests a piece: for random motions and middles, the widest
    # piece whose middle keeps the margin plus B_j w / 2 + 1e-5 (free_extra, found by
    # bisection) is free at the margin at 33 configurations across it (coal on every
    # pair, nothing pruned), self pairs included. The pair bounds are worst cases over
    # every direction, so this end-to-end check is looser than the containment tests
    # above, which are the tight ones.
    from cukekin._core.col import PRUNE_NONE
    from cukekin.collision._planner import _weights

    checker = _scene_checker(name)
    arm = checker.arm
    rng = np.random.default_rng(11)
    count = 96
    low, high = np.maximum(arm.lower, -np.pi), np.minimum(arm.upper, np.pi)
    a, b = rng.uniform(low, high, (2, count, arm.n))
    middle = rng.uniform(0.0, 1.0, count)
    q_mid = a + middle[:, None] * (b - a)
    sweep = np.abs(b - a) @ _weights(checker).T  # (count, S + P): B_j per motion

    def proven(half: np.ndarray) -> np.ndarray:
        return checker._free_extra(q_mid, sweep * half[:, None] + 1e-5)

    start = proven(np.zeros(count))
    lo, hi = np.zeros(count), np.ones(count)
    for _ in range(30):
        half = 0.5 * (lo + hi)
        ok = proven(half)
        lo, hi = np.where(ok, half, lo), np.where(ok, hi, half)
    assert (proven(lo) == start).all()
    t = middle[start, None] + lo[start, None] * np.linspace(-1.0, 1.0, 33)
    q = a[start, None] + t[..., None] * (b - a)[start, None]
    free = checker._free(q.reshape(-1, arm.n), checker.margin, PRUNE_NONE)
    assert free.all(), q.reshape(-1, arm.n)[~free][:3]
    assert start.sum() > count // 4  # many proven pieces, most of them cut short by obstacles
    assert (lo[start] < 0.25).mean() > 0.5
