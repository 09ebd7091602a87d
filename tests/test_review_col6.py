"""Review of the fused kernel's cheaper row (branch fusedrows): what was tried, and held.

The kernel now skips a run of self pairs (one link against the shapes of one joint) when
the link's bounding ball is apart from one ball holding them all, tests a coarse ball
against the other shape's bounding ball first, prunes scene shapes by a block's box of
centres and writes out a rotation about a frame axis. None of these may call a row free
that coal calls colliding, nor make a row's verdict depend on its block. Here arms built
to stress them (a hand of several primitives on one joint, two prismatic fingers, the
second a mimic, at and inside their limits, joints about x, y, z, negative and oblique
axes under turned origins), the Panda with a tool of primitives on its hand's joint and
its fingers locked, and per-row margins checked pair by pair against Pinocchio's loop
with each pair's own margin, at rows bisected to coal's free/colliding boundary.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from cukekin._core.col import FUSED_FREE, FUSED_HIT, PRUNE_NONE
from tests.collision_oracle import Oracle
from tests.hand_arms import boundary_rows as _boundary
from tests.hand_arms import hand_checker as _hand_checker
from tests.hand_arms import rows_in_limits as _rows
from tests.panda_scene import panda_scene, shared_row_checker
from tests.robots import PANDA_URDF, robot_arm, robot_file


def _verdicts(checker: ck.CollisionChecker, q: np.ndarray, margin: float) -> np.ndarray:
    out = np.empty(len(q), np.uint8)
    checker._core.fused_verdicts(np.ascontiguousarray(q), margin, True, out)
    return out


def _assert_coal_s(checker: ck.CollisionChecker, q: np.ndarray, margin: float) -> None:
    """The kernel's verdicts, in blocks and one row a call, are proofs of coal's answers."""
    exact = checker._free(q, margin, PRUNE_NONE)
    blocks = _verdicts(checker, q, margin)
    one = np.array([_verdicts(checker, row[None], margin)[0] for row in q], np.uint8)
    assert np.array_equal(one, blocks)
    assert exact[blocks == FUSED_FREE].all()
    assert not exact[blocks == FUSED_HIT].any()
    assert (blocks == FUSED_FREE).any()


@pytest.mark.parametrize("seed", [0, 5, 9, 14, 17, 22, 31, 36])
def test_hands_of_many_primitives_on_prismatic_fingers_keep_coal_s_answers(seed: int) -> None:
    rng = np.random.default_rng(seed)
    checker = _hand_checker(rng)
    rows = _boundary(checker, rng, _rows(checker.arm, rng, 300), 0.0)
    for margin in (0.0, 0.003):
        _assert_coal_s(checker, rows, margin)


@pytest.mark.parametrize("seed", [0, 9, 22])
def test_edges_of_hand_arms_stop_at_coal_s_first_row(seed: int) -> None:
    # first_not_free's blocks leave a hit's later lanes undecided: the run skip reads them
    # as done, so an edge's first row not free must still be coal's, with one margin for
    # all pairs (the skip taken) and the same margin given per row (not taken).
    rng = np.random.default_rng(seed)
    checker = _hand_checker(rng)
    q = _rows(checker.arm, rng, 120)
    width = len(checker.shapes) + len(checker.self_pairs)
    s = np.linspace(0.0, 1.0, 37)[:, None]
    stops = set()
    for a, b in q.reshape(60, 2, -1):
        rows = np.ascontiguousarray(a + s * (b - a))
        for margin in (0.0, 0.003):
            exact = checker._free(rows, margin, PRUNE_NONE)
            want = int(np.argmin(exact)) if not exact.all() else len(rows)
            core = checker._core
            assert core.first_not_free(rows, margin, True, np.zeros(0)) == want
            per_row = np.full((len(rows), width), margin)
            assert core.first_not_free(rows, 0.0, True, per_row) == want
            stops.add(want == len(rows))
    assert stops == {True, False}  # edges free and edges not


def _tool(rng: np.random.Generator) -> ck.EndEffector:
    """2-5 primitives turned and offset about the tool frame (on the hand's joint)."""
    shapes = []
    for k in range(int(rng.integers(2, 6))):
        u, _, vt = np.linalg.svd(rng.normal(size=(3, 3)))
        turn = u @ vt
        pose = np.eye(4)
        pose[:3, :3] = turn if np.linalg.det(turn) > 0 else -turn
        pose[:3, 3] = rng.normal(0.0, 0.06, 3)
        kind = ("box", "sphere", "capsule", "cylinder")[k % 4]
        count = {"box": 3, "sphere": 1}.get(kind, 2)
        sizes = tuple(float(v) for v in rng.uniform(0.005, 0.05, count))
        shapes.append(ck.EndEffectorShape(f"t{k}", kind, sizes, pose))  # type: ignore[arg-type]
    return ck.EndEffector(tuple(shapes))


@pytest.mark.parametrize(("seed", "finger"), [(0, None), (1, 0.0), (4, 0.04), (5, None)])
def test_the_panda_with_a_tool_and_locked_fingers_keeps_coal_s_answers(
    seed: int, finger: float | None
) -> None:
    rng = np.random.default_rng(seed)
    arm = robot_arm("panda")
    if finger is not None:
        arm = arm.locked({"panda_finger_joint1": finger})
    urdf = robot_file(PANDA_URDF)
    checker = ck.CollisionChecker(
        arm,
        panda_scene() if seed % 2 else ck.Scene(),
        package_dirs=[urdf.parents[4]],
        srdf=robot_file("panda_description/srdf/panda.srdf"),
        end_effector=_tool(rng),
    )
    q = rng.uniform(arm.lower, arm.upper, (300, arm.n))
    if finger is None:
        q[::2, -1] = rng.choice([0.0, 0.04], 150)  # the fingers shut and open
    rows = _boundary(checker, rng, q, 0.0)
    _assert_coal_s(checker, rows, 0.0)


def test_per_row_margins_equal_pinocchio_s_loop_with_each_pair_s_margin() -> None:
    checker = shared_row_checker()
    arm = checker.arm
    rng = np.random.default_rng(1)
    q = np.ascontiguousarray(rng.uniform(arm.lower, arm.upper, (300, arm.n)))
    shapes, pairs = len(checker.shapes), len(checker.self_pairs)
    extra = rng.uniform(0.0, 0.03, (len(q), shapes + pairs))
    extra *= rng.random(extra.shape) < 0.5
    got = checker._free_extra(q, extra)
    oracle = Oracle(checker)
    # The oracle's pairs: each scene row against every arm shape, then the self pairs.
    columns = np.concatenate(
        [np.tile(np.arange(shapes), checker._rows.kinds.shape[0]), shapes + np.arange(pairs)]
    )
    want = np.empty(len(q), bool)
    for i, row in enumerate(q):
        for request, column in zip(oracle.gdata.collisionRequests, columns, strict=True):
            request.security_margin = checker.margin + extra[i, column]
        hit = pin.computeCollisions(
            oracle.model, oracle.data, oracle.geometry, oracle.gdata, row, True
        )
        want[i] = not hit
    assert np.array_equal(got, want)
    assert 0 < got.sum() < len(q)
    core = checker._core
    one = [
        core.first_not_free(q[i : i + 1], checker.margin, True, extra[i : i + 1])
        for i in range(len(q))
    ]
    assert np.array_equal(np.array(one) == 1, got)
