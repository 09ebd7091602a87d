"""The exact check of a row the fused kernel leaves open, on the pairs it left open only.

With ``record`` the kernel lists, for a single row it leaves open, the pairs its balls
could not prove apart (src/core/collision/fused.hpp, FusedScratch::open_codes), and
``free_rows`` checks those alone (CheckerImpl::free_listed: only the arm shapes they name
placed, from Pinocchio's placements as ``place`` computes them); a block of 2 to 8 rows
takes ``free_one`` as before. A pair left off the list, or a shape placed with other
bits, would change an answer here: every test compares the one-row calls (``PRUNE_FUSED``
on one row: the kernel on, its list used) and the blocks with coal on every pair
(``PRUNE_NONE``), the exact path alone (``PRUNE_UNFUSED``) and Pinocchio's own loop
(tests/collision_oracle.py), on the rows the kernel leaves open.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from cukekin import _core
from cukekin._core.col import FUSED_OPEN, PRUNE_FUSED, PRUNE_NONE, PRUNE_UNFUSED
from tests.collision_oracle import Oracle, all_answers, near_contact_rows
from tests.hand_arms import boundary_rows, hand_checker, rows_in_limits
from tests.panda_scene import panda_checker, shared_panda_checker, shared_row_checker


def _verdicts(checker: ck.CollisionChecker, q: np.ndarray, margin: float) -> np.ndarray:
    out = np.empty(len(q), np.uint8)
    checker._core.fused_verdicts(np.ascontiguousarray(q), margin, checker.self_collision, out)
    return out


def _open_rows(checker: ck.CollisionChecker, count: int, seed: int, margin: float) -> np.ndarray:
    """Random rows in the limits the kernel leaves open, at least 40 of them."""
    arm = checker.arm
    q = np.random.default_rng(seed).uniform(arm.lower, arm.upper, (count, arm.n))
    rows = q[_verdicts(checker, q, margin) == FUSED_OPEN]
    assert len(rows) >= 40
    return np.ascontiguousarray(rows)


def _one_by_one(checker: ck.CollisionChecker, q: np.ndarray, margin: float) -> np.ndarray:
    """Each row alone through the kernel (one lane) and its list."""
    return np.array([checker._free(row[None], margin, PRUNE_FUSED)[0] for row in q], bool)


def _assert_listed_equal_exact(checker: ck.CollisionChecker, q: np.ndarray, margin: float) -> None:
    """Blocks, single rows and the exact path alone agree; coal on every pair too, but for
    a pair within GJK's 1e-6 m of the margin (docs/collisions.md: there the bounds are
    exact and coal's answer is its tolerance's)."""
    q = np.ascontiguousarray(q)
    fused = checker._free(q, margin, PRUNE_FUSED)
    assert np.array_equal(fused, checker._free(q, margin, PRUNE_UNFUSED))
    assert np.array_equal(_one_by_one(checker, q, margin), fused)
    differ = fused != checker._free(q, margin, PRUNE_NONE)
    if differ.any():
        distance, _, _ = checker._clearance(np.ascontiguousarray(q[differ]))
        assert (np.abs(distance - margin) <= 1.1e-6).all()


@pytest.mark.parametrize("margin", [0.0, 0.002])
def test_panda_rows_left_open_are_coal_s_and_pinocchio_s(margin: float) -> None:
    checker = shared_panda_checker()
    rows = _open_rows(checker, 2000, 3, margin)
    exact = all_answers(checker, rows, margin)  # fused blocks, free_one, Pinocchio's loop
    assert not exact.all()
    assert exact.any() or margin > 0  # at 0: open rows both free and colliding
    assert np.array_equal(_one_by_one(checker, rows, margin), exact)


def test_panda_rows_at_coal_s_boundary_mixed_into_blocks() -> None:
    checker = shared_panda_checker()
    rng = np.random.default_rng(8)
    near = near_contact_rows(checker, rng, 200, 12)
    far = rng.uniform(checker.arm.lower, checker.arm.upper, (len(near), checker.arm.n))
    rows = np.concatenate([near, far])[rng.permutation(2 * len(near))]
    assert (_verdicts(checker, rows, 0.0) == FUSED_OPEN).sum() >= len(near) // 2
    exact = all_answers(checker, rows, 0.0)
    assert np.array_equal(_one_by_one(checker, rows, 0.0), exact)


def test_the_plant_row_left_open_is_coal_s() -> None:
    checker = shared_row_checker()
    rows = _open_rows(checker, 8000, 4, checker.margin)
    exact = all_answers(checker, rows, checker.margin)
    assert np.array_equal(_one_by_one(checker, rows, checker.margin), exact)


@pytest.mark.parametrize("seed", [0, 5, 9, 14, 17, 22])
def test_hand_arms_at_the_boundary_keep_coal_s_answers(seed: int) -> None:
    rng = np.random.default_rng(seed)
    checker = hand_checker(rng)
    rows = boundary_rows(checker, rng, rows_in_limits(checker.arm, rng, 300), 0.0)
    for margin in (0.0, 0.003):
        _assert_listed_equal_exact(checker, rows, margin)


def test_self_collision_off_lists_scene_pairs_only() -> None:
    checker = panda_checker(self_collision=False)
    rows = _open_rows(checker, 4000, 6, checker.margin)
    exact = checker._free(rows, checker.margin, PRUNE_NONE)
    assert exact.any() and not exact.all()
    for prune in (PRUNE_FUSED, PRUNE_UNFUSED):
        assert np.array_equal(checker._free(rows, checker.margin, prune), exact)
    assert np.array_equal(_one_by_one(checker, rows, checker.margin), exact)
    # With them on, the same rows collide more often: the self pairs were left out.
    assert shared_panda_checker()._free(rows, checker.margin, PRUNE_FUSED).sum() < exact.sum()


def test_per_row_margins_on_the_open_rows_equal_pinocchio_s_loop() -> None:
    checker = shared_panda_checker()
    arm = checker.arm
    rng = np.random.default_rng(12)
    q = np.ascontiguousarray(rng.uniform(arm.lower, arm.upper, (400, arm.n)))
    shapes, pairs = len(checker.shapes), len(checker.self_pairs)
    extra = rng.uniform(0.0, 0.02, (len(q), shapes + pairs))
    extra *= rng.random(extra.shape) < 0.5
    got = checker._free_extra(q, extra)
    oracle = Oracle(checker)
    columns = np.concatenate(
        [np.tile(np.arange(shapes), checker._rows.kinds.shape[0]), shapes + np.arange(pairs)]
    )
    want = np.empty(len(q), bool)
    for i, row in enumerate(q):
        for request, column in zip(oracle.gdata.collisionRequests, columns, strict=True):
            request.security_margin = checker.margin + extra[i, column]
        want[i] = not pin.computeCollisions(
            oracle.model, oracle.data, oracle.geometry, oracle.gdata, row, True
        )
    assert np.array_equal(got, want)
    core = checker._core
    one = [
        core.first_not_free(q[i : i + 1], checker.margin, True, extra[i : i + 1])
        for i in range(len(q))
    ]
    assert np.array_equal(np.array(one) == 1, want)


def test_free_touching_still_leaves_out_its_obstacle() -> None:
    # free_touching's rows skip the kernel (its lists know no skipped obstacle).
    checker = shared_row_checker()
    rows = _open_rows(checker, 8000, 9, checker.margin)
    index = len(checker.scene.names) - 1
    without = checker.without(checker.scene.names[index])
    got = checker.free_touching(rows, np.full(len(rows), index))
    assert np.array_equal(got, without._free(rows, checker.margin, PRUNE_NONE))


def test_rows_listed_whole_non_finite_far_and_after_an_edge_s_hit() -> None:
    # A non-finite row, a shape beyond kFarPlaced (a prismatic joint far outside its
    # limits) and the rows of an edge after its first hit are checked whole (kOpenAll).
    from tests.robots import prismatic_urdf

    arm = ck.Arm.from_urdf(prismatic_urdf())
    scene = ck.Scene()
    scene.add_box((0.3, 0.0, 0.4), (0.2, 0.2, 0.2), np.eye(3), name="b")
    scene.add_sphere((0.0, 0.4, 0.5), 0.1, name="s")
    checker = ck.CollisionChecker(arm, scene)
    rng = np.random.default_rng(2)
    q = rng.uniform(arm.lower, arm.upper, (64, arm.n))
    prismatic = arm.joint_names.index("p1")
    q[3, 0] = np.nan
    q[9, 1] = np.inf
    q[17, prismatic] = 1e6
    q[30, prismatic] = -3e4
    q = np.ascontiguousarray(q)
    fused = checker._free(q, 0.0, PRUNE_FUSED)
    assert not fused[3] and not fused[9]
    finite = np.isfinite(q).all(axis=1)
    assert np.array_equal(fused[finite], checker._free(q[finite], 0.0, PRUNE_NONE))
    assert np.array_equal(_one_by_one(checker, q, 0.0), fused)
    one = [checker._core.free_one(row, 0.0, True) for row in q[finite]]
    assert one == fused[finite].tolist()
    core = checker._core
    s = np.linspace(0.0, 1.0, 24)[:, None]
    for a, b in q[finite][:20].reshape(10, 2, -1):
        edge = np.ascontiguousarray(a + s * (b - a))
        exact = checker._free(edge, 0.0, PRUNE_NONE)
        want = int(np.argmin(exact)) if not exact.all() else len(edge)
        assert core.first_not_free(edge, 0.0, True, np.zeros(0)) == want


SIMD_SCRIPT = textwrap.dedent(
    """
    import sys
    import numpy as np
    sys.path.insert(0, sys.argv[3])
    import cukekin as ck
    from cukekin._core.col import PRUNE_FUSED
    from tests.panda_scene import shared_panda_checker
    checker = shared_panda_checker()
    q = np.load(sys.argv[2])
    out = {"blocks": checker._free(q, 0.0, PRUNE_FUSED)}
    out["one"] = np.array([checker._free(r[None], 0.0, PRUNE_FUSED)[0] for r in q])
    np.savez(sys.argv[1], path=ck.simd_path(), **out)
    """
)


def test_every_simd_path_gives_the_same_answers_on_the_open_rows(tmp_path: Path) -> None:
    checker = shared_panda_checker()
    rows = _open_rows(checker, 2500, 21, 0.0)
    np.save(tmp_path / "rows.npy", rows)
    exact = checker._free(rows, 0.0, PRUNE_NONE)
    order = ["scalar", "avx2", "avx512"]
    root = str(Path(__file__).resolve().parents[1])
    for path in order[: order.index(_core.simd_cpu()) + 1]:
        target = tmp_path / f"{path}.npz"
        script = [sys.executable, "-c", SIMD_SCRIPT, str(target), str(tmp_path / "rows.npy"), root]
        subprocess.run(script, env={**os.environ, "CUKEKIN_SIMD": path}, check=True)
        got = dict(np.load(target))
        assert str(got["path"]) == path
        assert np.array_equal(got["blocks"], exact), path
        assert np.array_equal(got["one"], exact), path
