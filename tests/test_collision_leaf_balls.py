"""The sphere models' third level, the leaf balls, and the fused kernel's second pass.

Containment: every point of a primitive arm shape, and every vertex and triangle point of
a mesh, lies in a coarse ball, in a fine ball of its group and in a leaf of that fine
ball (spheres.cpp), on every test mesh: the Panda's links, the tube, long thin triangles,
random and degenerate meshes. The kernel's second pass (fused.cpp: the leaves where a fine
ball is not apart, a mesh's witnesses against a primitive) proves rows free or colliding
only where coal agrees, on random and near-contact rows, with and without margins and self
pairs; and it decides most of the rows the first pass left open on the Panda scene.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin._core.col import FUSED_FREE, FUSED_HIT, FUSED_OPEN, PRUNE_NONE
from tests.collision_oracle import near_contact_rows
from tests.mesh_arm import mesh_checker, primitive_points, strip_tube
from tests.panda_scene import shared_panda_checker, shared_row_checker
from tests.tube_arm import ringed_tube, tube_arm


# The next two as tests/test_collision_spheres.py's levels (no test module imports another).
def _levels(
    checker: ck.CollisionChecker, g: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Shape g's coarse, fine and leaf balls (x, y, z, radius) and their groups' starts."""
    core = checker._core
    coarse = np.array(core.balls(g, False)).reshape(-1, 4)
    fine = np.array(core.balls(g, True)).reshape(-1, 4)
    leaf = np.array(core.leaf_balls(g)).reshape(-1, 4)
    first, leaf_first = np.array(core.ball_groups(g)), np.array(core.leaf_groups(g))
    assert len(first) == len(coarse) + 1 and first[0] == 0 and first[-1] == len(fine)
    assert len(leaf_first) == len(fine) + 1 and leaf_first[0] == 0 and leaf_first[-1] == len(leaf)
    assert (np.diff(leaf_first) > 0).all(), "a fine ball without leaves"
    return coarse, fine, first, leaf, leaf_first


def _in_three_levels(points: np.ndarray, checker: ck.CollisionChecker, g: int) -> np.ndarray:
    """Whether each point (P, 3) lies in a coarse ball, a fine one of it and a leaf of that."""
    coarse, fine, first, leaf, leaf_first = _levels(checker, g)

    def inside(balls: np.ndarray) -> np.ndarray:
        d = np.linalg.norm(points[:, None, :] - balls[None, :, :3], axis=2)
        within: np.ndarray = d <= balls[None, :, 3]
        return within

    in_coarse, in_fine, in_leaf = inside(coarse), inside(fine), inside(leaf)
    ok = np.zeros(len(points), bool)
    for i in range(len(coarse)):
        for j in range(first[i], first[i + 1]):
            ok |= (
                in_coarse[:, i]
                & in_fine[:, j]
                & in_leaf[:, leaf_first[j] : leaf_first[j + 1]].any(1)
            )
    return ok


def _mesh_points(shape: ck.ArmShape, rng: np.random.Generator) -> np.ndarray:
    """A mesh shape's vertices, random points of its triangles and its edges' midpoints."""
    assert shape.vertices is not None and shape.triangles is not None
    vertices, triangles = np.asarray(shape.vertices), np.asarray(shape.triangles)
    weights = rng.dirichlet((1.0, 1.0, 1.0), size=(4, len(triangles)))
    on_triangles = np.einsum("stk,tkd->std", weights, vertices[triangles]).reshape(-1, 3)
    edges = 0.5 * (vertices[triangles] + vertices[np.roll(triangles, 1, axis=1)])
    return np.concatenate([vertices, on_triangles, edges.reshape(-1, 3)])


def test_every_panda_mesh_lies_in_its_leaves_and_the_leaves_are_tight() -> None:
    checker = shared_panda_checker()
    rng = np.random.default_rng(0)
    meshes = 0
    for g, shape in enumerate(checker.shapes):
        if shape.kind == "mesh":
            meshes += 1
            points = _mesh_points(shape, rng)
        else:
            points = primitive_points(shape.kind, tuple(shape.params), rng)
        assert _in_three_levels(points, checker, g).all(), shape.name
        _, fine, _, leaf, _ = _levels(checker, g)
        # The leaves are the tight level: half the fine balls' radius or less.
        assert np.median(leaf[:, 3]) <= 0.5 * np.median(fine[:, 3]) + 1e-9, shape.name
        if shape.kind == "mesh":
            assert np.median(leaf[:, 3]) < 0.012, shape.name  # [m] a link's leaves: mm
    assert meshes == 9


@settings(max_examples=30, deadline=None)
@given(
    kind=st.sampled_from(["sphere", "box", "capsule", "cylinder"]),
    sizes=st.tuples(*(st.floats(1e-3, 1.0) for _ in range(3))),
    seed=st.integers(0, 2**32 - 1),
)
def test_primitive_shapes_lie_in_their_leaves(
    kind: str, sizes: tuple[float, float, float], seed: int
) -> None:
    params = {"sphere": sizes[:1], "box": sizes, "capsule": sizes[:2], "cylinder": sizes[:2]}
    shape = ck.EndEffectorShape("probe", kind, params[kind])  # type: ignore[arg-type]
    checker = ck.CollisionChecker(
        ck.CucumberArm(), ck.Scene(), end_effector=ck.EndEffector((shape,))
    )
    g = [s.name for s in checker.shapes].index("end_effector/probe")
    points = primitive_points(kind, params[kind], np.random.default_rng(seed))
    assert _in_three_levels(points, checker, g).all()


def test_the_cucumber_arm_s_shapes_lie_in_their_leaves() -> None:
    checker = shared_row_checker()
    rng = np.random.default_rng(1)
    for g, shape in enumerate(checker.shapes):
        points = primitive_points(shape.kind, tuple(shape.params), rng)
        assert _in_three_levels(points, checker, g).all(), shape.name


@pytest.mark.parametrize(("sides", "rings"), [(24, 6), (8, 2)])
def test_the_tube_lies_in_its_leaves(tmp_path: Path, sides: int, rings: int) -> None:
    checker = tube_arm(tmp_path, ck.Scene(), sides, rings)
    (shape,) = checker.shapes
    assert _in_three_levels(_mesh_points(shape, np.random.default_rng(2)), checker, 0).all()
    vertices, _ = ringed_tube(sides, rings)
    assert len(np.asarray(shape.vertices)) == len(vertices)


def test_long_thin_triangles_lie_in_small_leaves(tmp_path: Path) -> None:
    vertices, triangles = strip_tube(1.0, 0.04, 8)  # 1 m strips: the leaves cut them again
    checker = mesh_checker(tmp_path, vertices, triangles)
    (shape,) = checker.shapes
    assert _in_three_levels(_mesh_points(shape, np.random.default_rng(3)), checker, 0).all()
    _, _, _, leaf, _ = _levels(checker, 0)
    assert leaf[:, 3].max() < 0.03


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(4, 40),
    scale=st.sampled_from([1e-3, 1.0, 50.0]),
    repeat=st.booleans(),
)
def test_drawn_meshes_lie_in_their_leaves(
    seed: int, count: int, scale: float, repeat: bool
) -> None:
    rng = np.random.default_rng(seed)
    vertices = rng.normal(size=(count + 2, 3)) * scale * rng.uniform(0.01, 1.0, 3)
    triangles = rng.integers(0, len(vertices), (count, 3))
    if repeat:  # degenerate triangles: a corner twice, or all three the same
        triangles[0, 1] = triangles[0, 0]
        triangles[1] = triangles[1, 0]
    with tempfile.TemporaryDirectory() as folder:
        checker = mesh_checker(Path(folder), vertices, triangles)
    (shape,) = checker.shapes
    assert _in_three_levels(_mesh_points(shape, rng), checker, 0).all()


def _verdicts(checker: ck.CollisionChecker, q: np.ndarray, margin: float, self: bool) -> np.ndarray:
    out = np.empty(len(q), np.uint8)
    checker._core.fused_verdicts(np.ascontiguousarray(q, dtype=float), margin, self, out)
    return out


def _assert_sound(
    checker: ck.CollisionChecker, q: np.ndarray, margin: float, self: bool
) -> np.ndarray:
    """The verdicts of q, each proof checked against coal on every pair."""
    verdicts = _verdicts(checker, q, margin, self)
    exact = np.empty(len(q), np.uint8)
    checker._core.free(np.ascontiguousarray(q, dtype=float), margin, self, exact, PRUNE_NONE)
    exact = exact.astype(bool)
    assert exact[verdicts == FUSED_FREE].all(), "a row proven free collides"
    assert not exact[verdicts == FUSED_HIT].any(), "a row proven colliding is free"
    # One row at a time, the same verdicts (the single-row kernel's second pass).
    single = np.array([_verdicts(checker, row[None], margin, self)[0] for row in q[:300]])
    assert np.array_equal(single, verdicts[:300])
    return verdicts


def test_most_rows_the_first_pass_left_open_are_decided_on_the_panda() -> None:
    checker = shared_panda_checker()
    q = np.random.default_rng(0).uniform(
        checker.arm.lower, checker.arm.upper, (4096, checker.arm.n)
    )
    verdicts = _assert_sound(checker, q, checker.margin, True)
    # Without the leaves and witnesses 15.5 % of these rows are open (docs/performance.md).
    assert (verdicts == FUSED_OPEN).mean() < 0.06
    assert (verdicts == FUSED_FREE).mean() > 0.63 and (verdicts == FUSED_HIT).mean() > 0.28


@pytest.mark.parametrize("margin", [0.0, 0.001, 0.004, 0.02])
def test_near_contact_verdicts_of_the_panda_hold_to_coal(margin: float) -> None:
    checker = shared_panda_checker()
    rng = np.random.default_rng(7)
    near = near_contact_rows(checker, rng, pairs=300, boundaries=60)
    assert len(near) >= 7 * 40
    verdicts = _assert_sound(checker, near, margin, True)
    if margin == 0.0:  # within 1e-3 rad of contact: some left to coal, some proven
        assert (verdicts == FUSED_OPEN).any() and (verdicts != FUSED_OPEN).any()


def test_scene_pairs_alone_hold_to_coal() -> None:
    checker = shared_panda_checker()
    q = np.random.default_rng(3).uniform(
        checker.arm.lower, checker.arm.upper, (1500, checker.arm.n)
    )
    near = near_contact_rows(checker, np.random.default_rng(4), 200, 30)
    for rows in (q, near):
        _assert_sound(checker, rows, 0.0, False)


def test_the_tube_swept_past_primitives_holds_to_coal(tmp_path: Path) -> None:
    scene = ck.Scene()
    scene.add_box((0.2, 0.0, 0.0), (0.02, 0.02, 0.2), np.eye(3), name="post")
    scene.add_box((0.0, 0.2, 0.0335), (0.1, 0.1, 0.004), np.eye(3), name="board")  # 1.5 mm over
    scene.add_capsule((-0.2, 0.0, -0.1), (-0.2, 0.0, 0.1), 0.01, name="stem")
    scene.add_sphere((0.0, -0.25, 0.0), 0.02, name="fruit")
    checker = tube_arm(tmp_path, scene, 24, 6)
    q = np.linspace(-3.0, 3.0, 2401)[:, None] + 1.3e-4
    for margin in (0.0, 0.0005, 0.002):
        verdicts = _assert_sound(checker, q, margin, False)
        assert (verdicts == FUSED_HIT).any() and (verdicts == FUSED_FREE).any()
