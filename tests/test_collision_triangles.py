"""Mesh-against-primitive answers of the exact path (collision/queries.cpp) near contact.

Where the balls leave an arm mesh near a solid primitive (a scene box, capsule, sphere or
cylinder, or the Panda's finger boxes in a self pair), the exact path decides by its
witness vertices, its deep hulls and coal's own traversal. On random and near-contact rows
of the Panda among small primitives placed about it, and of a closed tube swept past
primitives, every pruning, the one-configuration call and Pinocchio's loop must give the
same answers.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import cukekin as ck
from cukekin._core.col import FUSED_OPEN
from tests.collision_oracle import all_answers, near_contact_rows
from tests.robots import PANDA_URDF, robot_arm, robot_file
from tests.tube_arm import tube_arm


def _clutter(seed: int) -> ck.Scene:
    """40 small primitives of every kind (1 to 6 cm) about the Panda's reach."""
    rng = np.random.default_rng(seed)
    scene = ck.Scene()
    for k in range(40):
        center = rng.uniform((-0.5, -0.5, 0.05), (0.6, 0.5, 1.0))
        while np.hypot(center[0], center[1]) < 0.25 and center[2] < 0.45:  # clear of link0, 1
            center = rng.uniform((-0.5, -0.5, 0.05), (0.6, 0.5, 1.0))
        size = rng.uniform(0.01, 0.06, 3)
        kind = k % 4
        if kind == 0:
            rotation = Rotation.random(random_state=rng.integers(2**31)).as_matrix()
            scene.add_box(center, size, rotation, name=f"box{k}")
        elif kind == 1:
            axis = rng.normal(size=3)
            half = 0.5 * size[1] * axis / np.linalg.norm(axis)
            scene.add_capsule(center - half, center + half, 0.5 * size[0], name=f"pill{k}")
        elif kind == 2:
            scene.add_sphere(center, 0.5 * size[0], name=f"ball{k}")
        else:  # a thin board, the kind a link's face grazes
            scene.add_box(center, (size[0], size[1], 0.004), np.eye(3), name=f"board{k}")
    return scene


def _checker(seed: int) -> ck.CollisionChecker:
    urdf = robot_file(PANDA_URDF)
    return ck.CollisionChecker(
        robot_arm("panda"),
        _clutter(seed),
        package_dirs=[urdf.parents[4]],
        srdf=robot_file("panda_description/srdf/panda.srdf"),
    )


@pytest.mark.parametrize("seed", [0, 1])
def test_the_panda_among_small_primitives_is_coal_s_answer(seed: int) -> None:
    checker = _checker(seed)
    rng = np.random.default_rng(seed)
    q = rng.uniform(checker.arm.lower, checker.arm.upper, (800, checker.arm.n))
    verdicts = np.empty(len(q), np.uint8)
    checker._core.fused_verdicts(np.ascontiguousarray(q), 0.0, True, verdicts)
    # The rows the exact path decides, its proofs among them, are many.
    assert (verdicts == FUSED_OPEN).mean() > 0.05
    for margin in (0.0, 0.003):
        free = all_answers(checker, q, margin)
        assert 0.05 < free.mean() < 0.95
    near = near_contact_rows(checker, rng, 300, 30)
    free = all_answers(checker, near, 0.0)
    assert free.any() and not free.all()


@pytest.mark.parametrize(("sides", "rings"), [(24, 6), (96, 40)])
def test_a_tube_swept_past_primitives_is_coal_s_answer(
    tmp_path: Path, sides: int, rings: int
) -> None:
    # 288 triangles and 7680: a small mesh and a big one.
    scene = ck.Scene()
    scene.add_box((0.2, 0.0, 0.0), (0.02, 0.02, 0.2), np.eye(3), name="post")
    scene.add_box((0.0, 0.2, 0.0335), (0.1, 0.1, 0.004), np.eye(3), name="board")  # 1.5 mm over
    scene.add_capsule((-0.2, 0.0, -0.1), (-0.2, 0.0, 0.1), 0.01, name="stem")
    scene.add_sphere((0.0, -0.25, 0.0), 0.02, name="fruit")
    checker = tube_arm(tmp_path, scene, sides, rings)
    # The turn sweeps the tube's side and end past each: near contact on both sides.
    q = np.linspace(-3.0, 3.0, 1201)[:, None] + 1.3e-4
    for margin in (0.0, 0.002):
        free = all_answers(checker, q, margin)
        assert free.any() and not free.all()
