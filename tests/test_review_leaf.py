"""Review of the leaf balls (branch rev-leaf): hostile arm meshes against coal.

A triangle collinear but for rounding (a segment's three points under a non-uniform URDF
scale: twice its area 1e-18 m^2) passed the positive-area test, and coal called a sphere
0.06 to 0.4 m from it colliding: the fused kernel and ``free_one`` (right) then disagreed
with coal's whole-mesh check. Such a triangle is now left out as a zero-area one
(shapes.cpp, kept_triangles), so every path agrees.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin._core.col import FUSED_FREE, FUSED_HIT, PRUNE_NONE
from tests.mesh_arm import mesh_checker


def _assert_sound(checker: ck.CollisionChecker, q: np.ndarray, margin: float) -> np.ndarray:
    """The fused verdicts and free_one of rows q, each against coal on the whole mesh."""
    q = np.ascontiguousarray(q, dtype=float)
    verdicts = np.empty(len(q), np.uint8)
    checker._core.fused_verdicts(q, margin, False, verdicts)
    exact = np.empty(len(q), np.uint8)
    checker._core.free(q, margin, False, exact, PRUNE_NONE)
    free = exact.astype(bool)
    assert free[verdicts == FUSED_FREE].all(), "a row proven free collides"
    assert not free[verdicts == FUSED_HIT].any(), "a row proven colliding is free"
    single = np.array([checker._core.free_one(row, margin, False) for row in q])
    assert np.array_equal(single, free), "free_one and coal's whole-mesh check disagree"
    return verdicts


# A triangle in the plane x = 0 and a segment (three collinear points, as one triangle).
_VERTICES = np.array(
    [[0, 0.05, 0], [0, 0.3, 0], [0, 0.05, 0.3], [0, 0.1, 0.1], [0, 0.2, 0.2], [0, 0.3, 0.3]],
    dtype=float,
)


@pytest.mark.parametrize("scale", ["1 1 1", "1 0.2 3", "2 3 0.7"])
@pytest.mark.parametrize("margin", [0.0, 0.002])
def test_a_segment_as_a_triangle_scaled_holds_to_coal(
    tmp_path: Path, scale: str, margin: float
) -> None:
    scene = ck.Scene()
    scene.add_sphere((0.0, -0.25, 0.0), 0.02, name="fruit")
    checker = mesh_checker(
        tmp_path, _VERTICES, np.array([(0, 1, 2), (3, 4, 5)]), scene, scale, limit=3.2
    )
    q = np.linspace(-3.1, 3.1, 1501)[:, None] + 1.3e-4
    verdicts = _assert_sound(checker, q, margin)
    assert (verdicts == FUSED_FREE).any() and (verdicts == FUSED_HIT).any()


def test_a_mesh_of_one_scaled_segment_is_refused(tmp_path: Path) -> None:
    scene = ck.Scene()
    scene.add_sphere((0.0, -0.25, 0.0), 0.02, name="fruit")
    with pytest.raises(ck.InvalidArgumentError, match="positive area"):
        mesh_checker(tmp_path, _VERTICES, np.array([(3, 4, 5)]), scene, "1 0.2 3", limit=3.2)
