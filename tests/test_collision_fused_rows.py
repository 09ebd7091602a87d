"""The fused kernel's cheaper row (collision/fused.cpp, branch fusedrows) keeps coal's answers.

Four tests now run before the kernel's older ones, and each is a proof that those would
fail too: a block's box of bounding-ball centres against the scene shapes' boxes, a
link's coarse ball against the other shape's bounding ball in a self pair, a link's
bounding ball against one ball holding a run of pairs' other shapes (the hand and its
fingers on one joint), and the limits computed once when no row has margins of its own.
So every answer stays coal's, and a row's verdict does not depend on its block: the
rows near the arm's own contacts (where those runs and pairs are decided) and rows next
to non-finite ones are checked here against coal, row by row and in blocks.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

import cukekin as ck
from cukekin._core.col import FUSED_FREE, FUSED_LANES, PRUNE_NONE
from tests.collision_oracle import all_answers, near_contact_rows
from tests.panda_scene import shared_panda_checker, shared_row_checker
from tests.robots import PANDA_URDF, robot_arm, robot_file


@cache
def _bare_panda() -> ck.CollisionChecker:
    """The Panda with nothing around it: only its self pairs decide."""
    urdf = robot_file(PANDA_URDF)
    srdf = robot_file("panda_description/srdf/panda.srdf")
    return ck.CollisionChecker(
        robot_arm("panda"), ck.Scene(), package_dirs=[urdf.parents[4]], srdf=srdf
    )


def _verdicts(checker: ck.CollisionChecker, q: np.ndarray, margin: float) -> np.ndarray:
    out = np.empty(len(q), np.uint8)
    checker._core.fused_verdicts(np.ascontiguousarray(q), margin, True, out)
    return out


def _one_by_one(checker: ck.CollisionChecker, q: np.ndarray, margin: float) -> np.ndarray:
    return np.array([_verdicts(checker, row[None], margin)[0] for row in q], np.uint8)


@pytest.mark.parametrize("margin", [0.0, 0.01])
def test_rows_at_the_arms_own_contacts_equal_coal(margin: float) -> None:
    checker = _bare_panda()
    rows = near_contact_rows(checker, np.random.default_rng(61), pairs=300, boundaries=10)
    assert len(rows) >= 7 * 5
    answers = all_answers(checker, rows, margin)
    assert not answers.all()
    assert answers.any() or margin > 0  # (the boundaries are margin 0's)
    # In blocks with random rows (most of which the balls decide): each row's verdict is
    # its own, and those proven free are free.
    arm = checker.arm
    mixed = np.random.default_rng(65).uniform(arm.lower, arm.upper, (2 * len(rows), arm.n))
    mixed[::3][: len(rows)] = rows[: len(mixed[::3])]
    verdicts = _verdicts(checker, mixed, margin)
    assert np.array_equal(_one_by_one(checker, mixed, margin), verdicts)
    assert (verdicts == FUSED_FREE).any()
    assert all_answers(checker, mixed[verdicts == FUSED_FREE], margin).all()


def test_random_rows_of_the_bare_panda_equal_coal() -> None:
    checker = _bare_panda()
    q = np.random.default_rng(62).uniform(checker.arm.lower, checker.arm.upper, (3000, 8))
    free = checker.free(q)
    assert np.array_equal(free, checker._free(q, checker.margin, PRUNE_NONE))
    verdicts = _verdicts(checker, q, checker.margin)
    assert np.array_equal(_one_by_one(checker, q[:600], checker.margin), verdicts[:600])
    assert free[verdicts == FUSED_FREE].all()


@pytest.mark.parametrize("scene", ["panda", "cucumber"])
def test_zero_extra_margins_give_the_same_answers_as_none(scene: str) -> None:
    # With per-row margins the kernel reads a limit per column; without, it computes
    # them once: all zero, the two must agree row by row.
    checker = shared_panda_checker() if scene == "panda" else shared_row_checker()
    q = np.random.default_rng(63).uniform(
        checker.arm.lower, checker.arm.upper, (2000, checker.arm.n)
    )
    width = len(checker.shapes) + len(checker.self_pairs)
    zeros = np.zeros((len(q), width))
    free = checker.free(q)
    assert np.array_equal(checker._free_extra(q, zeros), free)
    core = checker._core
    for lo in range(0, 400, FUSED_LANES):
        rows = q[lo : lo + FUSED_LANES]
        plain = core.first_not_free(rows, checker.margin, True, np.zeros(0))
        assert (
            core.first_not_free(rows, checker.margin, True, zeros[lo : lo + FUSED_LANES]) == plain
        )


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, 1e300])
def test_a_non_finite_row_leaves_its_blocks_other_rows_alone(bad: float) -> None:
    # A NaN centre drops out of a block's box and its run balls meet everything: the
    # block's other rows keep the verdicts they have in blocks of their own.
    for checker in (shared_panda_checker(), _bare_panda()):
        q = np.random.default_rng(64).uniform(checker.arm.lower, checker.arm.upper, (800, 8))
        want = _verdicts(checker, q, checker.margin)
        spoilt = q.copy()
        lanes = np.arange(0, len(q), FUSED_LANES) + 3
        spoilt[lanes, 1] = bad
        got = _verdicts(checker, spoilt, checker.margin)
        keep = np.ones(len(q), bool)
        keep[lanes] = False
        assert np.array_equal(got[keep], want[keep])
        if not np.isfinite(bad):  # left to the exact path (which refuses them)
            assert (got[lanes] != FUSED_FREE).all()
        # (A joint at 1e300 rad is an angle like any other: its row is decided.)


def test_a_scene_of_many_shapes_gives_every_row_coal_s_answer() -> None:
    # Past 64 scene shapes within a shape's reach one row takes the block's path (the
    # centres' box, then the list of shapes it leaves near): the same verdicts alone and
    # in blocks, and coal's answers.
    scene = ck.plant_row(plants=7, fruit_per_plant=3, seed=0).scene
    centres = np.random.default_rng(66).uniform((0.3, -0.6, 0.0), (1.2, 0.6, 1.2), (300, 3))
    for k, c in enumerate(centres):
        scene.add_sphere(c, 0.01, name=f"leaf{k}")
    checker = ck.CollisionChecker(ck.CucumberArm(), scene)
    q = np.random.default_rng(67).uniform(checker.arm.lower, checker.arm.upper, (800, 4))
    verdicts = _verdicts(checker, q, checker.margin)
    assert np.array_equal(_one_by_one(checker, q, checker.margin), verdicts)
    free = checker.free(q)
    assert np.array_equal(free, checker._free(q, checker.margin, PRUNE_NONE))
    assert free.any() and not free.all()
    assert free[verdicts == FUSED_FREE].all()
