"""Review of the fused kernel's one-row path (fused.cpp) against its blocks.

A row's verdict must not depend on the other rows of its block: the one-row path (a block
of one) and the blocks give each row the same verdict. Scene meshes broke it: the kernel
bounds a mesh by its outer capsule, looser than its box for a flat mesh, and in a block
where some row's ball box met the mesh's box, every row took the capsule's test, so a
row whose own box proves it apart was left open (the exact path then ran on it) though
alone it was proven free.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin._core.col import FUSED_FREE, FUSED_OPEN, PRUNE_FUSED, PRUNE_NONE
from tests.tube_arm import tube_arm

_LIFT = """
<robot name="lift">
  <link name="base"/>
  <link name="carriage"><collision><geometry><box size="0.04 0.04 0.04"/></geometry>
  </collision></link>
  <link name="tool"/>
  <joint name="lift" type="prismatic"><parent link="base"/><child link="carriage"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="0.4" velocity="1" effort="1"/></joint>
  <joint name="tip" type="fixed"><parent link="carriage"/><child link="tool"/></joint>
</robot>
"""


def _plate_checker() -> ck.CollisionChecker:
    """A box lifted above a flat mesh plate 0.4 m square (its outer capsule is ~0.2 m thick)."""
    corners = np.array([[-0.2, -0.2, 0.0], [0.2, -0.2, 0.0], [0.2, 0.2, 0.0], [-0.2, 0.2, 0.0]])
    scene = ck.Scene()
    scene.add_mesh_arrays(corners, np.array([[0, 1, 2], [0, 2, 3]]), name="plate")
    arm = ck.Arm.from_urdf(_LIFT, "tool")
    return ck.CollisionChecker(arm, scene, self_collision=False, end_effector=ck.EndEffector())


def _verdicts(checker: ck.CollisionChecker, q: np.ndarray, margin: float) -> np.ndarray:
    out = np.empty(len(q), np.uint8)
    checker._core.fused_verdicts(np.ascontiguousarray(q), margin, False, out)
    return out


@pytest.mark.parametrize("margin", [0.0, 0.005])
def test_a_rows_verdict_does_not_depend_on_the_rows_of_its_block(margin: float) -> None:
    checker = _plate_checker()
    # Rows 3 cm above the plate (the box's face 1 cm over it: its ball's box meets the
    # plate's) and rows 6 to 15 cm above (apart by their boxes, inside the plate's capsule).
    near = np.array([[0.03]])
    high = np.linspace(0.06, 0.15, 7)[:, None]
    alone = np.array([_verdicts(checker, row[None], margin)[0] for row in high])
    assert (alone == FUSED_FREE).all()
    assert _verdicts(checker, near, margin)[0] == FUSED_OPEN
    block = _verdicts(checker, np.concatenate([near, high]), margin)
    assert np.array_equal(block[1:], alone)
    # And the answers: free, as coal has them.
    assert checker._free(np.ascontiguousarray(high), margin, PRUNE_NONE).all()
    assert checker.free(np.concatenate([near, high])).tolist() == [True] * 8


_PATHS = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, sys.argv[1])
    import numpy as np
    from tests.test_review_col5 import _plate_checker, _verdicts
    checker = _plate_checker()
    q = np.linspace(0.0, 0.2, 41)[:, None]
    block = _verdicts(checker, q, 0.0)
    alone = np.array([_verdicts(checker, row[None], 0.0)[0] for row in q])
    assert np.array_equal(block, alone), (block, alone)
    """
)


@pytest.mark.parametrize("simd", ["scalar", "avx2", None])
def test_every_simd_path_gives_a_row_one_verdict(simd: str | None) -> None:
    env = dict(os.environ)
    env.pop("CUKEKIN_SIMD", None)
    if simd is not None:
        env["CUKEKIN_SIMD"] = simd
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    done = subprocess.run(
        [sys.executable, "-c", _PATHS, root], env=env, capture_output=True, text=True
    )
    if simd == "avx2" and "avx2" in done.stderr and done.returncode != 0:
        pytest.skip("this CPU has no AVX2")
    assert done.returncode == 0, done.stderr


def test_the_core_refuses_a_margin_coal_cannot_take() -> None:
    # A NaN margin answered (some rows free), and a negative one on a checker with a mesh
    # passed coal's own exception (its source file and function) out of free, free_one and
    # free_skip; a negative one on primitives stays a penetration depth.
    checker = _plate_checker()
    core = checker._core
    q = np.linspace(0.0, 0.2, 300)[:, None]
    out = np.empty(len(q), np.uint8)
    skip = np.zeros((len(q), 2), np.int32)
    for margin in (-0.01, float("nan")):
        with pytest.raises(ValueError, match=r"free: margin is a number"):
            core.free(q, margin, False, out, PRUNE_NONE)
        with pytest.raises(ValueError, match=r"free_one: margin is a number"):
            core.free_one(np.array([0.1]), margin, False)
        with pytest.raises(ValueError, match=r"free_skip: margin is a number"):
            core.free_skip(q, margin, False, skip, out)
    scene = ck.Scene()
    scene.add_box((0.0, 0.0, -0.02), (0.4, 0.4, 0.02), name="plate")  # 1 cm into the box
    boxes = ck.CollisionChecker(
        checker.arm, scene, self_collision=False, end_effector=ck.EndEffector()
    )
    assert boxes._core.free_one(np.array([0.0]), -0.03, False) is True
    assert boxes._core.free_one(np.array([0.0]), 0.0, False) is False
    with pytest.raises(ValueError, match=r"free_one: margin is a number"):
        boxes._core.free_one(np.array([0.0]), float("nan"), False)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_a_tube_among_flat_meshes_gets_each_rows_verdict_alone(tmp_path: Path, seed: int) -> None:
    # Random flat and round mesh plates and primitives about a turning tube: each row's
    # verdict in its blocks is its verdict alone, and the answers are the exact path's.
    rng = np.random.default_rng(seed)
    scene = ck.Scene()
    for k in range(10):  # in a ring about the tube's sweep, 0.3 to 0.5 m out
        angle, radius = rng.uniform(-np.pi, np.pi), rng.uniform(0.3, 0.5)
        centre = (radius * np.cos(angle), radius * np.sin(angle), rng.uniform(-0.1, 0.1))
        corners = rng.uniform(-0.1, 0.1, (5, 3)) * (1.0, 1.0, 0.02 if k % 2 else 0.5)
        scene.add_mesh_arrays(
            centre + corners, np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4]]), name=f"plate{k}"
        )
    scene.add_box((0.2, 0.0, 0.0), (0.02, 0.02, 0.2), name="post")
    scene.add_sphere((0.0, -0.25, 0.0), 0.02, name="fruit")
    checker = tube_arm(tmp_path, scene)
    q = np.ascontiguousarray(rng.uniform(-3.0, 3.0, (400, 1)))
    for margin in (0.0, 0.004):
        block = _verdicts(checker, q, margin)
        alone = np.array([_verdicts(checker, row[None], margin)[0] for row in q])
        assert np.array_equal(block, alone)
        assert np.array_equal(
            checker._free(q, margin, PRUNE_FUSED), checker._free(q, margin, PRUNE_NONE)
        )
