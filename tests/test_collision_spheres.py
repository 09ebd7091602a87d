"""The checker's sphere models (spheres.cpp) and the queries that prune with them.

Containment: every point of a primitive arm shape, and every vertex and triangle point
of a mesh, lies in a coarse ball and in a fine ball of that coarse ball's group. The
answers: ``free`` equals coal on every pair (``PRUNE_NONE``), the checker before the
spheres (``PRUNE_CAPSULES``) and Pinocchio + coal (tests/collision_oracle.py), on 10^4
random configurations of the Panda scene and the cucumber arm among plants.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin._core.col import PRUNE_CAPSULES, PRUNE_NONE, PRUNE_SPHERES
from tests.collision_oracle import Oracle, in_balls
from tests.mesh_arm import mesh_checker, primitive_points, strip_tube
from tests.panda_scene import panda_checker, shared_panda_checker, shared_row_checker

CONFIGS = 10_000


_panda, _cucumber = shared_panda_checker, shared_row_checker


def _configs(checker: ck.CollisionChecker, count: int, seed: int = 0) -> np.ndarray:
    arm = checker.arm
    return np.random.default_rng(seed).uniform(arm.lower, arm.upper, (count, arm.n))


def _balls(checker: ck.CollisionChecker, g: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    core = checker._core
    coarse = np.array(core.balls(g, False)).reshape(-1, 4)
    fine = np.array(core.balls(g, True)).reshape(-1, 4)
    return coarse, fine, np.array(core.ball_groups(g))


def _covered(points: np.ndarray, checker: ck.CollisionChecker, g: int) -> np.ndarray:
    """Whether each point (P, 3), in shape g's frame, is in a coarse ball and its group's."""
    coarse, fine, first = _balls(checker, g)
    assert first[0] == 0 and first[-1] == len(fine) and len(first) == len(coarse) + 1
    assert (np.diff(first) > 0).all()
    return in_balls(points, (coarse, fine, first))


@settings(max_examples=40, deadline=None)
@given(
    kind=st.sampled_from(["sphere", "box", "capsule", "cylinder"]),
    sizes=st.tuples(*(st.floats(1e-3, 1.0) for _ in range(3))),
    seed=st.integers(0, 2**32 - 1),
)
def test_primitive_shapes_lie_in_their_balls(
    kind: str, sizes: tuple[float, float, float], seed: int
) -> None:
    params = {"sphere": sizes[:1], "box": sizes, "capsule": sizes[:2], "cylinder": sizes[:2]}
    shape = ck.EndEffectorShape("probe", kind, params[kind])  # type: ignore[arg-type]
    checker = ck.CollisionChecker(
        ck.CucumberArm(), ck.Scene(), end_effector=ck.EndEffector((shape,))
    )
    g = [s.name for s in checker.shapes].index("end_effector/probe")
    points = primitive_points(kind, params[kind], np.random.default_rng(seed))
    assert _covered(points, checker, g).all()


def test_the_arms_primitives_lie_in_their_balls() -> None:
    checker = _cucumber()
    rng = np.random.default_rng(0)
    for g, shape in enumerate(checker.shapes):
        points = primitive_points(shape.kind, tuple(shape.params), rng)
        assert _covered(points, checker, g).all(), shape.name


def test_every_mesh_vertex_and_triangle_lies_in_its_balls() -> None:
    checker = _panda()
    rng = np.random.default_rng(0)
    meshes = 0
    for g, shape in enumerate(checker.shapes):
        if shape.kind != "mesh":
            points = primitive_points(shape.kind, tuple(shape.params), rng)
            assert _covered(points, checker, g).all(), shape.name
            continue
        meshes += 1
        assert shape.vertices is not None and shape.triangles is not None
        vertices, triangles = np.asarray(shape.vertices), np.asarray(shape.triangles)
        weights = rng.dirichlet((1.0, 1.0, 1.0), size=len(triangles))
        on_triangles = np.einsum("tk,tkd->td", weights, vertices[triangles])
        assert _covered(vertices, checker, g).all(), shape.name
        assert _covered(on_triangles, checker, g).all(), shape.name
        coarse, fine, _ = _balls(checker, g)
        assert 1 <= len(coarse) <= 4 and len(coarse) <= len(fine) <= 16
    assert meshes == 9


def _assert_mesh_in_balls(checker: ck.CollisionChecker, rng: np.random.Generator) -> None:
    (shape,) = checker.shapes
    assert shape.vertices is not None and shape.triangles is not None
    vertices, triangles = np.asarray(shape.vertices), np.asarray(shape.triangles)
    weights = rng.dirichlet((1.0, 1.0, 1.0), size=(8, len(triangles)))
    on_triangles = np.einsum("stk,tkd->std", weights, vertices[triangles]).reshape(-1, 3)
    edges = vertices[triangles] * 0.5 + vertices[np.roll(triangles, 1, axis=1)] * 0.5
    points = np.concatenate([vertices, on_triangles, edges.reshape(-1, 3)])
    assert _covered(points, checker, 0).all()


def test_long_thin_triangles_are_cut_so_the_fine_balls_stay_small(tmp_path: Path) -> None:
    # A 1 m rod 4 cm wide of 64 triangles, each side a full-length strip: before the
    # triangles were cut, every ball held some strip's both ends (radius ~0.5 m).
    vertices, triangles = strip_tube(1.0, 0.04, 8)
    checker = mesh_checker(tmp_path, vertices, triangles)
    _assert_mesh_in_balls(checker, np.random.default_rng(1))
    coarse, fine, _ = _balls(checker, 0)
    assert coarse[:, 3].max() < 0.2 and fine[:, 3].max() < 0.07


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(4, 40),
    scale=st.sampled_from([1e-3, 1.0, 50.0]),
    repeat=st.booleans(),
)
def test_drawn_meshes_lie_in_their_balls(seed: int, count: int, scale: float, repeat: bool) -> None:
    rng = np.random.default_rng(seed)
    vertices = rng.normal(size=(count + 2, 3)) * scale * rng.uniform(0.01, 1.0, 3)
    triangles = rng.integers(0, len(vertices), (count, 3))
    if repeat:  # degenerate triangles: a corner twice, or all three the same
        triangles[0, 1] = triangles[0, 0]
        triangles[1] = triangles[1, 0]
    with tempfile.TemporaryDirectory() as folder:
        checker = mesh_checker(Path(folder), vertices, triangles)
    _assert_mesh_in_balls(checker, rng)


def test_a_mesh_too_big_to_cut_finely_still_lies_in_its_balls(tmp_path: Path) -> None:
    # 4096 triangles, each as long as the mesh: cut to 1/16 of it, they would pass the
    # piece budget, so the cut edge doubles until they fit.
    rng = np.random.default_rng(2)
    vertices = rng.uniform(-0.5, 0.5, (3000, 3))
    vertices[:, 1:] *= 0.05
    vertices[::2, 0] = -0.5
    vertices[1::2, 0] = 0.5
    triangles = rng.integers(0, len(vertices), (4096, 3))
    checker = mesh_checker(tmp_path, vertices, triangles)
    _assert_mesh_in_balls(checker, rng)


def _modes(checker: ck.CollisionChecker, q: np.ndarray) -> dict[int, np.ndarray]:
    return {
        p: checker._free(q, checker.margin, p) for p in (PRUNE_SPHERES, PRUNE_CAPSULES, PRUNE_NONE)
    }


@pytest.mark.parametrize("scene", ["panda", "cucumber"])
def test_pruned_free_equals_coal_on_every_pair_and_pinocchio(scene: str) -> None:
    checker = _panda() if scene == "panda" else _cucumber()
    q = _configs(checker, CONFIGS)
    modes = _modes(checker, q)
    assert np.array_equal(modes[PRUNE_SPHERES], modes[PRUNE_NONE])
    assert np.array_equal(modes[PRUNE_CAPSULES], modes[PRUNE_NONE])
    assert np.array_equal(checker.free(q), modes[PRUNE_NONE])
    assert np.array_equal(Oracle(checker).free(q), modes[PRUNE_NONE])
    assert 0.05 < modes[PRUNE_NONE].mean() < 0.98  # both kinds of answer are tested


def test_margins_and_large_scenes_prune_to_the_same_answers() -> None:
    # A margin grows every test; 200 extra leaves take the scene through coal's tree.
    scene = ck.plant_row(plants=7, fruit_per_plant=3, seed=0).scene
    for k, c in enumerate(np.random.default_rng(1).uniform((0.5, -1, 0), (1.5, 1, 1.5), (200, 3))):
        scene.add_sphere(c, 0.02, name=f"leaf{k}")
    for checker in (
        ck.CollisionChecker(ck.CucumberArm(), scene),
        ck.CollisionChecker(ck.CucumberArm(), _cucumber().scene, margin=0.03),
        panda_checker(margin=0.02),
    ):
        q = _configs(checker, 1500, seed=2)
        modes = _modes(checker, q)
        assert np.array_equal(modes[PRUNE_SPHERES], modes[PRUNE_NONE])
        assert np.array_equal(modes[PRUNE_CAPSULES], modes[PRUNE_NONE])


def test_free_touching_equals_the_checker_without_that_obstacle() -> None:
    checker = _cucumber()
    q = _configs(checker, 1000, seed=3)
    name = checker.scene.names[-1]
    touches = np.full(len(q), len(checker.scene.names) - 1)
    without = checker.without(name)
    assert np.array_equal(
        checker.free_touching(q, touches), without._free(q, checker.margin, PRUNE_NONE)
    )


def test_thread_counts_give_the_same_answers(monkeypatch: pytest.MonkeyPatch) -> None:
    checker = _panda()
    q = _configs(checker, 2000, seed=4)
    every = checker.free(q)
    monkeypatch.setenv("CUKEKIN_NUM_THREADS", "1")
    assert np.array_equal(checker.free(q), every)


@pytest.mark.parametrize("scene", ["panda", "cucumber"])
def test_one_configuration_equals_the_batch(scene: str) -> None:
    checker = _panda() if scene == "panda" else _cucumber()
    q = _configs(checker, 1000, seed=5)
    batch = checker.free(q)
    one = np.array([bool(checker.free(row)) for row in q])
    assert np.array_equal(one, batch)
    lists = np.array([bool(checker.free([float(v) for v in row])) for row in q[:50]])
    assert np.array_equal(lists, batch[:50])
    result = checker.free(q[0])
    assert result.shape == () and result.dtype == bool and not result.flags.writeable


def test_one_configuration_of_odd_input() -> None:
    checker = _panda()
    n = checker.arm.n
    q = _configs(checker, 1, seed=6)[0]
    expected = bool(checker.free(q[None])[0])
    wide = np.zeros(2 * n)
    wide[::2] = q
    assert bool(checker.free(wide[::2])) == expected  # strided: the general path
    assert bool(checker.free(q.astype(np.float32))) == bool(
        checker.free(q.astype(np.float32)[None])[0]
    )
    assert bool(checker.free(tuple(q))) == expected
    for bad in (np.nan, np.inf, -np.inf):
        row = q.copy()
        row[3] = bad
        with pytest.raises(ck.NonFiniteError, match="q"):
            checker.free(row)
    with pytest.raises(ck.ShapeError, match="q"):
        checker.free(q[:-1])
    with pytest.raises(ck.ShapeError, match="q"):
        checker.free(np.zeros(0))
    with pytest.raises(ck.InvalidArgumentError, match="q"):
        checker.free(["a"] * n)
    huge = np.full(n, 1e300)  # finite: checked, whatever the joints' wrap
    assert bool(checker.free(huge)) == bool(checker.free(huge[None])[0])


def test_the_core_refuses_bad_prune_and_odd_single_rows() -> None:
    core = _cucumber()._core
    out = np.empty(1, np.uint8)
    with pytest.raises(ValueError, match="prune"):
        core.free(np.zeros((1, core.nq)), 0.0, True, out, 7)
    with pytest.raises(ValueError, match="self_hits"):
        core.self_hits(np.zeros((2, core.nq)), np.empty(1, np.uint8))
    assert core.free_one(np.zeros(core.nq + 1), 0.0, True) is None
    assert core.free_one("text", 0.0, True) is None
    assert core.free_one(None, 0.0, True) is None


def test_per_shape_margins_prune_to_the_same_answers() -> None:
    # free_extra (the path checks' sweep margins) with one extra margin everywhere is free
    # at the larger margin, which coal on every pair decides.
    checker = _panda()
    q = _configs(checker, 1500, seed=7)
    width = len(checker.shapes) + len(checker.self_pairs)
    for extra in (0.0, 0.01, 0.05):
        grown = checker._free_extra(q, np.full((len(q), width), extra))
        assert np.array_equal(grown, checker._free(q, checker.margin + extra, PRUNE_NONE))
